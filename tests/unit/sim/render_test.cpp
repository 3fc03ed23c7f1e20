// The camera image: format, markers where the ground truth says, a cluttered scene behind the clear gel,
// determinism from seeds, and the live mode driven by ContactState.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "field_metrics.hpp"
#include "tactile/sim/episode.hpp"

namespace tactile::sim {
namespace {

ContactState touching(const char* object, double force) {
  ContactState s;
  s.in_contact = true;
  s.normal_force_n = static_cast<float>(force);
  s.object_name = object;
  return s;
}

double grey_at(const cv::Mat& img, cv::Point2f p) {
  cv::Mat g;
  if (img.channels() == 3) {
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  } else {
    g = img;
  }
  return g.at<uint8_t>(static_cast<int>(std::lround(p.y)), static_cast<int>(std::lround(p.x)));
}

TEST(SimRender, FormatsAndSizes) {
  for (const auto& sensor : {SensorModel::fv640(), SensorModel::fv320()}) {
    for (const auto enc : {Encoding::Bgr8, Encoding::Mono8}) {
      SimConfig c;
      c.sensor = sensor;
      c.render.encoding = enc;
      Simulator sim(c);
      const Frame f = sim.step(ContactState{});
      EXPECT_EQ(f.image.cols, sensor.width);
      EXPECT_EQ(f.image.rows, sensor.height);
      EXPECT_EQ(f.image.type(), enc == Encoding::Bgr8 ? CV_8UC3 : CV_8UC1);
      EXPECT_EQ(f.truth.marker_px.size(), 180u);
      EXPECT_EQ(f.truth.field.rows, 30);
      EXPECT_EQ(f.truth.field.bounds, default_grid(sensor.width, sensor.height));
    }
  }
  SimConfig gt;
  gt.render_images = false;
  EXPECT_TRUE(Simulator(gt).step(ContactState{}).image.empty());
}

TEST(SimRender, MarkersAreDarkDotsWhereTheGroundTruthSaysOverAClutteredScene) {
  SimConfig c;
  c.render.glare_probability = 0;
  c.render.shadow_probability = 0;
  Simulator sim(c);
  sim.reset(3);
  const Frame f = sim.step(touching("plastic_ball", 8));
  cv::Mat grey;
  cv::cvtColor(f.image, grey, cv::COLOR_BGR2GRAY);
  int darker = 0, visible = 0;
  for (size_t m = 0; m < f.truth.marker_px.size(); ++m) {
    if (!f.truth.marker_visible[m]) continue;
    ++visible;
    const cv::Point2f p = f.truth.marker_px[m];
    const double centre = grey_at(grey, p);
    // Surround: a ring at 2.2 marker radii.
    double ring = 0;
    for (int k = 0; k < 8; ++k) {
      const double a = k * CV_PI / 4, r = 2.2 * c.sensor.marker_radius_px;
      ring += grey_at(grey, {static_cast<float>(p.x + r * std::cos(a)), static_cast<float>(p.y + r * std::sin(a))});
    }
    ring /= 8;
    darker += centre < ring - 15;
    EXPECT_LT(centre, 90) << "marker " << m << " centre grey";
  }
  EXPECT_GT(visible, 170);
  EXPECT_GT(darker, 0.9 * visible);
  // The gel is clear: the scene behind it is busy, not a flat grey field.
  cv::Scalar mean, sd;
  cv::meanStdDev(grey, mean, sd);
  EXPECT_GT(sd[0], 30);
  EXPECT_GT(mean[0], 60);
  EXPECT_LT(mean[0], 190);
}

TEST(SimRender, TheSceneMovesAndChangesBehindTheGel) {
  Simulator sim(SimConfig{});
  sim.reset(11);
  cv::Mat first;
  double diff = 0;
  for (int i = 0; i < 30; ++i) {
    const Frame f = sim.step(ContactState{});
    if (i == 0) first = f.image.clone();
    if (i == 29) diff = cv::norm(f.image, first, cv::NORM_L1) / f.image.total();
  }
  EXPECT_GT(diff, 5.0) << "mean absolute change over a second";
}

TEST(SimRender, MissingAndGlaredMarkersAreFlaggedInvisible) {
  SimConfig c;
  c.render = RenderOptions::worst();
  c.render.missing_marker_rate = 0.2;
  Simulator sim(c);
  int invisible = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    sim.reset(seed);
    const Frame f = sim.step(ContactState{});
    for (auto v : f.truth.marker_visible) invisible += v == 0;
  }
  EXPECT_GT(invisible, 3 * 180 * 0.1);
  EXPECT_LT(invisible, 3 * 180 * 0.6);
}

// The visibility annotation is computed from the scene behind each dot: a dot with at least half its
// footprint over a scene brighter than its ink shows in the image, one over a scene as dark as its ink
// does not (no camera could see it), and the annotation agrees with what the image shows.
TEST(SimRender, VisibilityFollowsTheContrastOfTheSceneBehindEachMarker) {
  SimConfig c;
  c.sensor = SensorModel::fv320();
  c.render.encoding = Encoding::Mono8;
  c.render.glare_probability = 0;
  c.render.shadow_probability = 0;
  c.render.missing_marker_rate = 0;
  Simulator sim(c);
  const double r = c.sensor.marker_radius_px;
  int shown = 0, shown_dark_centre = 0, hidden = 0, hidden_dark_centre = 0, hidden_total = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    sim.reset(seed);
    const Frame f = sim.step(ContactState{});
    const auto& t = f.truth;
    ASSERT_EQ(t.marker_contrast.size(), t.marker_px.size());
    ASSERT_EQ(t.marker_seen_fraction.size(), t.marker_px.size());
    ASSERT_EQ(t.marker_surround_dark.size(), t.marker_px.size());
    for (size_t m = 0; m < t.marker_px.size(); ++m) {
      EXPECT_GE(t.marker_seen_fraction[m], 0.f);
      EXPECT_LE(t.marker_seen_fraction[m], 1.f);
      EXPECT_GE(t.marker_surround_dark[m], 0.f);
      EXPECT_LE(t.marker_surround_dark[m], 1.f);
      EXPECT_EQ(t.marker_visible[m] != 0, t.marker_seen_fraction[m] >= 0.5f) << "marker " << m;
      const cv::Point2f p = t.marker_px[m];
      double ring = 0;
      for (int k = 0; k < 12; ++k) {
        const double a = k * CV_PI / 6, rr = 2.4 * r;
        ring +=
            grey_at(f.image, {static_cast<float>(p.x + rr * std::cos(a)), static_cast<float>(p.y + rr * std::sin(a))});
      }
      ring /= 12;
      const double centre = grey_at(f.image, p);
      if (t.marker_seen_fraction[m] >= 0.99f && t.marker_surround_dark[m] == 0.f && t.marker_contrast[m] > 40) {
        ++shown;  // a fully seen dot on a bright surround is a dark spot in the image, as dark as annotated
        shown_dark_centre += centre < ring - 0.5 * t.marker_contrast[m];
      }
      if (!t.marker_visible[m]) {
        ++hidden_total;
        if (t.marker_seen_fraction[m] < 0.2f) {
          ++hidden;  // over a scene as dark as the ink: the image is dark there with or without the dot
          hidden_dark_centre += centre < 50;
        }
      }
    }
  }
  EXPECT_GT(shown, 12 * 100);
  EXPECT_GT(shown_dark_centre, 0.95 * shown);
  EXPECT_GT(hidden_total, 0) << "a cluttered scene has dark parts behind some markers";
  EXPECT_GE(hidden_dark_centre, 0.9 * hidden);
  // A flat grey scene hides nothing; without images there is no annotation.
  SimConfig clean = c;
  clean.render = RenderOptions::clean();
  clean.render.encoding = Encoding::Mono8;
  const Frame f = Simulator(clean).step(ContactState{});
  for (size_t m = 0; m < f.truth.marker_px.size(); ++m) {
    EXPECT_TRUE(f.truth.marker_visible[m]);
    EXPECT_FLOAT_EQ(f.truth.marker_seen_fraction[m], 1.f);
    EXPECT_GT(f.truth.marker_contrast[m], 50.f);
  }
  SimConfig gt = c;
  gt.render_images = false;
  EXPECT_TRUE(Simulator(gt).step(ContactState{}).truth.marker_contrast.empty());
}

TEST(SimRender, LensDistortionKeepsGroundTruthConsistent) {
  SimConfig c;
  c.render = RenderOptions::clean();
  c.render.lens_k1 = -0.12;
  c.noise = NoiseModel::none();
  c.gel.relaxation_s = 0;
  Simulator sim(c);
  const Frame rest = sim.step(ContactState{});
  // At rest the field is zero and the markers sit at their (distorted) reference positions.
  for (size_t m = 0; m < rest.truth.marker_px.size(); ++m) {
    EXPECT_NEAR(rest.truth.marker_px[m].x, rest.truth.marker_ref_px[m].x, 1e-3);
  }
  EXPECT_LT(test::mean_magnitude(rest.truth.field), 1e-4);
  // A corner marker is pulled toward the centre by barrel distortion.
  const auto undistorted = c.sensor.mm_to_px(c.sensor.marker_reference_mm()[0]);
  EXPECT_GT(rest.truth.marker_ref_px[0].x, undistorted.x);
  EXPECT_GT(rest.truth.marker_ref_px[0].y, undistorted.y);
}

TEST(SimDeterminism, SameSeedSameEpisodeDifferentSeedDifferent) {
  SimConfig c;
  c.sensor = SensorModel::fv320();
  EpisodeGenerator a(c), b(c);
  const Episode e1 = a.generate(EventClass::TranslationalSlip, 77);
  const Episode e2 = b.generate(EventClass::TranslationalSlip, 77);
  const Episode e3 = b.generate(EventClass::TranslationalSlip, 78);
  ASSERT_EQ(e1.truth.size(), e2.truth.size());
  EXPECT_EQ(e1.script.description, e2.script.description);
  for (size_t i = 0; i < e1.truth.size(); ++i) {
    EXPECT_EQ(e1.truth[i].field, e2.truth[i].field) << "frame " << i;
    EXPECT_EQ(cv::norm(e1.images[i], e2.images[i], cv::NORM_INF), 0.0) << "frame " << i;
  }
  EXPECT_NE(e1.truth.back().field, e3.truth.back().field);
  // A generator reused for another episode gives the same result as a fresh one.
  EpisodeGenerator fresh(c);
  EXPECT_EQ(fresh.generate(EventClass::TranslationalSlip, 78).truth.back().field, e3.truth.back().field);
}

TEST(SimLive, StepFollowsTheContactStateAndRelaxesAfterRelease) {
  SimConfig c;
  c.sensor = SensorModel::fv320();
  Simulator sim(c);
  Frame f;
  for (int i = 0; i < 10; ++i) f = sim.step(touching("tennis_ball", 10), 1.0 / 30);
  EXPECT_EQ(sim.object().name, "tennis_ball") << "object looked up from the state";
  EXPECT_GT(f.truth.state.radius_mm, 1.0) << "Hertz radius filled in";
  const double pressed = test::mean_magnitude(f.truth.field_clean);
  EXPECT_GT(pressed, 0.2);
  ContactState off;
  off.object_name = "tennis_ball";
  for (int i = 0; i < 10; ++i) f = sim.step(off, 1.0 / 30);
  EXPECT_LT(test::mean_magnitude(f.truth.field_clean), 0.01 * pressed);
  EXPECT_EQ(sim.frame_index(), 20);
  // An object the catalogue does not know is made from the state.
  auto s = touching("mystery_mug", 5);
  s.object_shape = static_cast<uint8_t>(ObjectShape::Cylinder);
  s.friction = 0.4f;
  sim.step(s);
  EXPECT_EQ(sim.object().name, "mystery_mug");
  EXPECT_EQ(sim.object().shape, ObjectShape::Cylinder);
  EXPECT_FLOAT_EQ(static_cast<float>(sim.object().friction), 0.4f);
}

TEST(SimLive, ExtremeButValidStatesRenderWithoutTrouble) {
  SimConfig c;
  c.sensor = SensorModel::fv320();
  c.render = RenderOptions::worst();
  Simulator sim(c);
  ContactState s = touching("soda_can", 200);
  s.radius_mm = 100;
  s.shear_x_n = 500;
  s.torque_nm = -50;
  s.slip_state = static_cast<uint8_t>(SlipState::GrossSlip);
  s.slip_velocity_x_mmps = 1e4f;
  s.slip_angular_velocity_radps = 100;
  for (const cv::Point2f centre : {cv::Point2f(0, 0), cv::Point2f(900, -900), cv::Point2f(15.9f, 11.9f)}) {
    s.center_x_mm = centre.x;
    s.center_y_mm = centre.y;
    for (double dt : {1e-6, 1.0 / 30, 10.0}) {
      const Frame f = sim.step(s, dt);
      ASSERT_EQ(f.image.cols, 320);
      for (size_t m = 0; m < f.truth.marker_px.size(); ++m) {
        ASSERT_TRUE(std::isfinite(f.truth.marker_px[m].x) && std::isfinite(f.truth.marker_px[m].y));
      }
      for (size_t i = 0; i < f.truth.field.size(); ++i) {
        // The gel saturates: never more than its maximum displacement (2.2 mm = 22 px here) plus noise.
        ASSERT_LT(std::hypot(f.truth.field_clean.dx[i], f.truth.field_clean.dy[i]), 22.01);
      }
    }
  }
}

}  // namespace
}  // namespace tactile::sim
