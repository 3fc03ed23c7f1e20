// The physics of each event class, read off generated ground-truth fields (with the sensor noise model).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "field_metrics.hpp"
#include "tactile/sim/episode.hpp"

namespace tactile::sim {
namespace {

using test::measure;

SimConfig gt_config(SensorModel s = SensorModel::fv640()) {
  SimConfig c;
  c.sensor = s;
  c.render_images = false;
  return c;
}

// Contact centre in image px for frame i of an episode.
cv::Point2d centre_px(const Episode& ep, size_t i, const SensorModel& s) {
  const auto& st = ep.truth[i].state;
  return s.mm_to_px({st.center_x_mm, st.center_y_mm});
}

constexpr int kEpisodes = 10;

TEST(SimPhysics, MakingContactHasPositiveGrowingDivergence) {
  EpisodeGenerator gen(gt_config());
  const auto& s = gen.simulator().sensor();
  for (int k = 0; k < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::MakingContact, 100 + k);
    SCOPED_TRACE(ep.script.description);
    // First window frame in contact, and the last frame.
    size_t first = 0;
    for (size_t i = ep.window_begin; i < ep.truth.size(); ++i) {
      if (ep.truth[i].state.in_contact) {
        first = i;
        break;
      }
    }
    ASSERT_GT(first, 0u) << "contact never made inside the window";
    const size_t last = ep.truth.size() - 1;
    const cv::Point2d c = centre_px(ep, last, s);
    const double r = std::max(3.0, static_cast<double>(ep.truth[last].state.radius_mm)) * s.px_per_mm;
    const double d_before = measure(ep.truth[ep.window_begin].field, c.x, c.y, r).div;
    const double d_first = measure(ep.truth[first].field, c.x, c.y, r).div;
    const double d_last = measure(ep.truth[last].field, c.x, c.y, r).div;
    EXPECT_GT(d_last, 0.004) << "divergence at the end of the window";
    EXPECT_GT(d_last, d_first) << "divergence grows while pressing";
    EXPECT_LT(std::abs(d_before), 0.5 * d_last) << "before the contact the divergence is at the noise floor";
  }
}

TEST(SimPhysics, RotationalSlipHasCurlOfTheCommandedSignAndLittleMeanShift) {
  EpisodeGenerator gen(gt_config());
  const auto& s = gen.simulator().sensor();
  int positive = 0, negative = 0;
  for (int k = 0; k < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::RotationalSlip, 200 + k);
    SCOPED_TRACE(ep.script.description);
    ASSERT_NE(ep.script.rotation_sign, 0);
    (ep.script.rotation_sign > 0 ? positive : negative)++;
    const size_t last = ep.truth.size() - 1;
    const cv::Point2d c = centre_px(ep, last, s);
    const double r = std::max(3.0, static_cast<double>(ep.truth[last].state.radius_mm)) * s.px_per_mm;
    const auto local = measure(ep.truth[last].field, c.x, c.y, r);
    EXPECT_GT(local.curl * ep.script.rotation_sign, 0.004) << "curl " << local.curl;
    // Mean shift over the contact region (a disc around the contact inside the grid: the grid's border
    // would otherwise cut the field's symmetry).
    const auto all = measure(ep.truth[last].field, c.x, c.y, test::inside_radius(ep.truth[last].field, c.x, c.y, 3 * r));
    EXPECT_LT(std::hypot(all.mean_x, all.mean_y), 0.3 * all.mean_mag)
        << "mean shift (" << all.mean_x << ", " << all.mean_y << ") against mean |d| " << all.mean_mag;
  }
  EXPECT_GT(positive, 0);
  EXPECT_GT(negative, 0);
}

TEST(SimPhysics, TranslationalSlipShiftsAlongTheCommandedDirection) {
  EpisodeGenerator gen(gt_config());
  const auto& s = gen.simulator().sensor();
  int checked = 0;
  for (int k = 0; k < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::TranslationalSlip, 300 + k);
    SCOPED_TRACE(ep.script.description);
    const cv::Point2d dir = ep.script.direction;
    ASSERT_NEAR(std::hypot(dir.x, dir.y), 1.0, 1e-9);
    const auto& fl = ep.truth.back();
    const cv::Point2d c = centre_px(ep, ep.truth.size() - 1, s);
    const double r = std::max(3.0, static_cast<double>(fl.state.radius_mm)) * s.px_per_mm;
    // A slip can carry the contact off the gel window by the window's end: nothing left to measure there.
    if (test::inside_radius(fl.field, c.x, c.y, r) < r) continue;
    ++checked;
    const auto m = measure(fl.field, c.x, c.y, test::inside_radius(fl.field, c.x, c.y, 3 * r));
    const double along = m.mean_x * dir.x + m.mean_y * dir.y;
    const double across = std::abs(-m.mean_x * dir.y + m.mean_y * dir.x);
    EXPECT_GT(along, 0.15) << "mean shift along the direction, px";
    EXPECT_GT(along, 2.0 * across) << "the shift is along the direction, not across it";
    // The slip moves the contact along the direction.
    const auto& s0 = ep.truth[ep.window_begin].state;
    const auto& s1 = fl.state;
    const double moved = (s1.center_x_mm - s0.center_x_mm) * dir.x + (s1.center_y_mm - s0.center_y_mm) * dir.y;
    EXPECT_GT(moved, 0.5) << "contact centre travel along the direction, mm";
  }
  EXPECT_GE(checked, kEpisodes / 2);
}

TEST(SimPhysics, NoncontactStaysAtTheRealSensorNoiseFloor) {
  EpisodeGenerator gen(gt_config());
  double sum = 0, peak = 0;
  int n = 0;
  for (int k = 0; k < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::Noncontact, 400 + k);
    for (const auto& f : ep.window_fields()) {
      sum += test::mean_magnitude(f);
      ++n;
      for (size_t i = 0; i < f.size(); ++i) peak = std::max(peak, static_cast<double>(std::hypot(f.dx[i], f.dy[i])));
    }
  }
  const double mean = sum / n;
  // The gel's own jitter, before any camera or tracker: below what a tracker measures on a real FingerVision at rest
  // (fv_raspi: mean |d| 0.07-0.10 px, per-frame max 0.4-1.0 px), which adds the camera's noise through the tracker;
  // SimRegression.NoncontactFieldsAtTheRealSensorNoiseFloor holds the whole pipeline's fields to that floor.
  std::printf("noncontact truth: mean |d| %.3f px, largest %.2f px\n", mean, peak);
  EXPECT_GT(mean, 0.02);
  EXPECT_LT(mean, 0.05);
  EXPECT_GT(peak, 0.08);
  EXPECT_LT(peak, 1.0);
}

TEST(SimPhysics, NoiseFloorScalesWithTheImageAt320x240) {
  EpisodeGenerator gen(gt_config(SensorModel::fv320()));
  double sum = 0;
  int n = 0;
  for (int k = 0; k < 4; ++k) {
    for (const auto& f : gen.generate(EventClass::Noncontact, 450 + k).window_fields()) {
      sum += test::mean_magnitude(f);
      ++n;
    }
  }
  // Jitter is set in 640x480 pixels: half at 320x240.
  EXPECT_NEAR(sum / n, 0.031 / 2, 0.006);
}

TEST(SimPhysics, BreakingContactDecaysToTheNoiseFloor) {
  EpisodeGenerator gen(gt_config());
  for (int k = 0; k < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::BreakingContact, 500 + k);
    SCOPED_TRACE(ep.script.description);
    const double start = test::mean_magnitude(ep.truth[ep.window_begin].field);
    const double end = test::mean_magnitude(ep.truth.back().field);
    EXPECT_TRUE(ep.truth[ep.window_begin].state.in_contact);
    EXPECT_FALSE(ep.truth.back().state.in_contact);
    EXPECT_GT(start, 3 * end);
    EXPECT_LT(end, 0.2);
  }
}

TEST(SimPhysics, StableFieldBarelyChangesOverTheWindow) {
  EpisodeGenerator gen(gt_config());
  int steady = 0;
  for (int k = 0; k < 2 * kEpisodes && steady < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::Stable, 600 + k);
    if (ep.script.regrip_gain != 1.0) continue;  // RegripChangesTheNormalLoadWithoutSlip
    ++steady;
    SCOPED_TRACE(ep.script.description);
    const Field& a = ep.truth[ep.window_begin].field_clean;
    const Field& b = ep.truth.back().field_clean;
    double change = 0;
    for (size_t i = 0; i < a.size(); ++i) change += std::hypot(b.dx[i] - a.dx[i], b.dy[i] - a.dy[i]);
    change /= a.size();
    EXPECT_GT(test::mean_magnitude(b), 0.1) << "in contact";
    EXPECT_LT(change, 0.15 * test::mean_magnitude(b) + 0.02);
  }
  EXPECT_GE(steady, kEpisodes / 2);
}

// A regrip in a stable window is a step of the normal load on a held object: the contact stays in stick where it
// was, the load and the gel's compression follow the gain, and the tangential displacement does not travel.
TEST(SimPhysics, RegripChangesTheNormalLoadWithoutSlip) {
  EpisodeGenerator gen(gt_config());
  int tighter = 0, looser = 0;
  for (int k = 0; k < 4 * kEpisodes && tighter + looser < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::Stable, 600 + k);
    const double gain = ep.script.regrip_gain;
    if (gain == 1.0) continue;
    (gain > 1 ? tighter : looser)++;
    SCOPED_TRACE(ep.script.description);
    const auto& s0 = ep.truth[ep.window_begin].state;
    const auto& s1 = ep.truth.back().state;
    EXPECT_NE(ep.script.description.find("regrip"), std::string::npos);
    EXPECT_NEAR(s1.normal_force_n / s0.normal_force_n, gain, 0.12 * gain) << "load follows the regrip";
    EXPECT_NEAR(s1.center_x_mm, s0.center_x_mm, 0.35);
    EXPECT_NEAR(s1.center_y_mm, s0.center_y_mm, 0.35);
    for (size_t i = static_cast<size_t>(ep.window_begin); i < ep.truth.size(); ++i) {
      EXPECT_EQ(ep.truth[i].state.slip_state, static_cast<uint8_t>(SlipState::Stick)) << "frame " << i;
      EXPECT_EQ(ep.truth[i].state.event_class, static_cast<uint8_t>(EventClass::Stable)) << "frame " << i;
    }
    const double m0 = test::mean_magnitude(ep.truth[ep.window_begin].field_clean);
    const double m1 = test::mean_magnitude(ep.truth.back().field_clean);
    if (gain > 1.15) {
      EXPECT_GT(m1, m0) << "a tighter grip compresses the gel more";
    }
    if (gain < 0.9) {
      EXPECT_LT(m1, m0) << "a looser grip less";
    }
  }
  EXPECT_GE(tighter, 2);
  EXPECT_GE(looser, 1);
}

TEST(SimPhysics, RollingMovesTheContactPatchAlongTheDirection) {
  EpisodeGenerator gen(gt_config());
  const auto& s = gen.simulator().sensor();
  int checked = 0, centroids = 0;
  for (int k = 0; k < kEpisodes; ++k) {
    const Episode ep = gen.generate(EventClass::Rolling, 700 + k);
    SCOPED_TRACE(ep.script.description);
    // Centroid of the dilation magnitude, start vs end of the window.
    auto centroid = [&](const Field& f) {
      double sx = 0, sy = 0, sw = 0;
      for (int r = 0; r < f.rows; ++r)
        for (int c = 0; c < f.cols; ++c) {
          const double w = std::hypot(f.x(r, c), f.y(r, c));
          sx += w * (f.bounds.x_min + c * (f.bounds.x_max - f.bounds.x_min) / (f.cols - 1));
          sy += w * (f.bounds.y_min + r * (f.bounds.y_max - f.bounds.y_min) / (f.rows - 1));
          sw += w;
        }
      return cv::Point2d(sx / sw, sy / sw);
    };
    const auto& s0 = ep.truth[ep.window_begin].state;
    const auto& s1 = ep.truth.back().state;
    const double moved = (s1.center_x_mm - s0.center_x_mm) * ep.script.direction.x +
                         (s1.center_y_mm - s0.center_y_mm) * ep.script.direction.y;
    EXPECT_GT(moved * s.px_per_mm, 20) << "contact centre travel, px";
    // The centroid follows the patch while the patch lies inside the gel window at both ends (a large flat face
    // reaching past the window's edge can have its in-window centroid set by the rim entering the window).
    const auto inside = [&](const FrameTruth& fr) {
      const cv::Point2d c = s.mm_to_px({fr.state.center_x_mm, fr.state.center_y_mm});
      const double r = std::max(3.0, static_cast<double>(fr.state.radius_mm)) * s.px_per_mm;
      return fr.state.in_contact && test::inside_radius(fr.field, c.x, c.y, r) >= r;
    };
    if (inside(ep.truth.back()) && inside(ep.truth[ep.window_begin])) {
      ++centroids;
      const cv::Point2d c0 = centroid(ep.truth[ep.window_begin].field_clean);
      const cv::Point2d c1 = centroid(ep.truth.back().field_clean);
      EXPECT_GT((c1 - c0).dot(ep.script.direction), 0.0) << "the deformation travels with the contact";
    }
    // Rolling is not slip: wherever the deformation lies inside the grid, its mean shift is small.
    for (size_t i = ep.window_begin; i < ep.truth.size(); ++i) {
      const auto& fr = ep.truth[i];
      const cv::Point2d c = s.mm_to_px({fr.state.center_x_mm, fr.state.center_y_mm});
      const double r = std::max(3.0, static_cast<double>(fr.state.radius_mm)) * s.px_per_mm;
      if (!fr.state.in_contact || test::inside_radius(fr.field, c.x, c.y, 2 * r) < 2 * r) continue;
      ++checked;
      const auto m = measure(fr.field, 0, 0, 0);
      EXPECT_LT(std::hypot(m.mean_x, m.mean_y), 0.3 * m.mean_mag + 0.05) << "frame " << i;
    }
  }
  EXPECT_GE(checked, 30);
  EXPECT_GE(centroids, 3);
}

TEST(SimPhysics, EveryClassOnTheHeldOutObjectsToo) {
  EpisodeOptions opt;
  opt.objects = ObjectSet::HeldOut;
  EpisodeGenerator gen(gt_config(), opt);
  for (int c = 0; c < kNumEventClasses; ++c) {
    const Episode ep = gen.generate(static_cast<EventClass>(c), 800 + c);
    EXPECT_EQ(ep.truth.size(), static_cast<size_t>(opt.total_frames()));
    bool held_out = false;
    for (const auto& o : objects(ObjectSet::HeldOut)) held_out |= o.name == ep.script.object.name;
    EXPECT_TRUE(held_out) << ep.script.object.name;
    for (size_t i = ep.window_begin; i < ep.truth.size(); ++i) {
      EXPECT_EQ(ep.truth[i].state.event_class, c) << "window frames carry the label";
    }
  }
}

}  // namespace
}  // namespace tactile::sim
