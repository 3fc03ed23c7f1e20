#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <random>

#include "synth.hpp"
#include "tactile/core/error.hpp"
#include "tactile/tracking/pipeline.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
// Each reference marker of the tracker matched to the nearest true reference marker.
std::vector<int> match_reference(const MarkerTracker& t, const synth::Scene& s, float tol = 1.5f) {
  std::vector<int> m;
  for (const auto& r : t.reference()) {
    int best = -1;
    float bd = tol;
    for (size_t i = 0; i < s.reference.size(); ++i) {
      const float d = std::hypot(r.x - s.reference[i].x, r.y - s.reference[i].y);
      if (d < bd) {
        bd = d;
        best = static_cast<int>(i);
      }
    }
    m.push_back(best);
  }
  return m;
}

float median(std::vector<float> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void take_reference(Pipeline& p, const synth::Scene& s, int frames = 10) {
  for (int f = 0; f < frames; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f));
}
// A pipeline with these tracker options, its reference taken on the still scene, and its reference markers matched.
struct Referenced {
  std::unique_ptr<Pipeline> pipeline;
  std::vector<int> match;
  // The reference index of the scene's marker, or -1 if the reference does not hold it.
  int index_of(size_t marker) const {
    const auto it = std::find(match.begin(), match.end(), static_cast<int>(marker));
    return it == match.end() ? -1 : static_cast<int>(it - match.begin());
  }
};
Referenced referenced(const synth::Scene& s, const TrackerOptions& tracker) {
  PipelineOptions po;
  po.tracker = tracker;
  auto p = std::make_unique<Pipeline>(po);
  take_reference(*p, s);
  auto m = match_reference(p->tracker(), s);
  return {std::move(p), std::move(m)};
}
// A still dark disc drawn into img (a scene spot the size of a marker), centre with sub-pixel precision (4
// fractional bits).
void draw_spot(cv::Mat& img, cv::Point2f centre, float radius, int grey) {
  cv::circle(img, cv::Point(cvRound(centre.x * 16), cvRound(centre.y * 16)), cvRound(radius * 16), cv::Scalar(grey), -1,
             cv::LINE_AA, 4);
}

// Dark discs (ink 85 % opaque, grey 18, over the float scene) of this radius at these sub-pixel centres, edges
// integrated over the pixel (8 x 8 sub-samples) and blurred by a Gaussian of sigma blur; 8-bit.
cv::Mat ink_discs(const cv::Mat& scene, const std::vector<cv::Point2f>& centres, float radius, float blur) {
  cv::Mat ink(scene.size(), CV_32F, cv::Scalar(0));
  constexpr int kSuper = 8;
  const int reach = static_cast<int>(std::ceil(radius)) + 3;
  for (const auto& c : centres) {
    for (int y = static_cast<int>(c.y) - reach; y <= static_cast<int>(c.y) + reach; ++y)
      for (int x = static_cast<int>(c.x) - reach; x <= static_cast<int>(c.x) + reach; ++x) {
        int in = 0;
        for (int sy = 0; sy < kSuper; ++sy)
          for (int sx = 0; sx < kSuper; ++sx) {
            const float px = static_cast<float>(x) - 0.5f + (static_cast<float>(sx) + 0.5f) / kSuper - c.x;
            const float py = static_cast<float>(y) - 0.5f + (static_cast<float>(sy) + 0.5f) / kSuper - c.y;
            in += px * px + py * py <= radius * radius;
          }
        ink.at<float>(y, x) = static_cast<float>(in) / (kSuper * kSuper);
      }
  }
  cv::GaussianBlur(ink, ink, {0, 0}, blur);
  cv::Mat img32 = scene.mul(1.f - 0.85f * ink) + 0.85f * 18.f * ink;
  cv::Mat img;
  img32.convertTo(img, CV_8U);
  return img;
}

// Position errors of a detector with these options refining each true centre from centre + offset (search 3 px); a
// marker not found is a failure of the test.
std::vector<float> refine_errors(const cv::Mat& img, const std::vector<cv::Point2f>& truth, cv::Point2f offset,
                                 const DetectorOptions& options, float radius) {
  const MarkerDetector det(options);
  std::vector<float> err;
  for (const auto& c : truth) {
    const auto d = det.refine(img, c + offset, 3.f, radius);
    EXPECT_TRUE(d.has_value()) << "marker at " << c;
    if (d) err.push_back(std::hypot(d->position.x - c.x, d->position.y - c.y));
  }
  return err;
}

// The reference taken on a still scene with marker `target` hidden and `spot` (a function drawing a spot of the scene
// into the frame) standing beside it; the reference index standing for the marker, or -1 if none is within 6 px.
int reference_with_spot(Pipeline& p, const synth::Scene& s, size_t target, const std::function<void(cv::Mat&)>& spot) {
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[target] = 1;
  for (int f = 0; f < 10; ++f) {
    cv::Mat img = s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 900 + f, hidden);
    spot(img);
    p.process(img);
  }
  if (!p.tracker().has_reference()) return -1;
  const auto m = match_reference(p.tracker(), s, 6.f);
  const auto it = std::find(m.begin(), m.end(), static_cast<int>(target));
  return it == m.end() ? -1 : static_cast<int>(it - m.begin());
}

}  // namespace

TEST(Detector, FindsMarkersWithSubpixelCentres) {
  for (cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)}) {
    for (bool clutter : {false, true}) {
      synth::Scene s(size, 21, clutter);
      const cv::Mat img = s.render(synth::none());
      MarkerDetector det;
      const auto d = det.detect(img);
      int matched = 0;
      std::vector<float> err;
      for (const auto& r : s.reference) {
        float best = 1e9f;
        for (const auto& x : d) best = std::min(best, std::hypot(x.position.x - r.x, x.position.y - r.y));
        if (best < 2.f) {
          ++matched;
          err.push_back(best);
        }
      }
      // The correlation peak alone (no sub-pixel fit), and polished by the darkness centroid.
      auto refined_error = [&](const DetectorOptions& o) {
        const MarkerDetector det_o(o);
        std::vector<float> e;
        for (const auto& r : s.reference) {
          auto x = det_o.refine(img, r + cv::Point2f(0.6f, -0.4f), 3.f, det_o.radius_for(size.width));
          if (x) e.push_back(std::hypot(x->position.x - r.x, x->position.y - r.y));
        }
        return e;
      };
      DetectorOptions peak_only;
      peak_only.subpixel_fit = false;
      peak_only.radial_edges = false;
      const auto peak_err = refined_error(peak_only);
      DetectorOptions fit_only;
      fit_only.radial_edges = false;
      const auto fit_err = refined_error(fit_only);
      std::printf("%dx%d %s: median error %.3f px (detected: disc fit and radial edges), %.3f px (refined so), %.3f px "
                  "(disc fit only), %.3f px (correlation peak)\n",
                  size.width, size.height, clutter ? "cluttered" : "plain", median(err), median(refined_error({})),
                  median(fit_err), median(peak_err));
      // The sub-pixel fit of the disc is more precise than the correlation peak, and the radial edges after it more
      // precise still.
      EXPECT_LT(median(fit_err), median(peak_err)) << size << (clutter ? " cluttered" : " plain");
      EXPECT_LT(median(err), median(fit_err)) << size << (clutter ? " cluttered" : " plain");
      if (!clutter) {
        EXPECT_GE(matched, 178) << size;
        EXPECT_LT(median(err), 0.2f) << size;
        // Polishing the peak by the darkness centroid is more precise than the peak on such plain
        // surroundings.
        DetectorOptions o = peak_only;
        o.polish = true;
        const auto perr = refined_error(o);
        EXPECT_GE(perr.size(), 178u);
        EXPECT_LT(median(perr), median(peak_err)) << size;
      } else {
        // Markers merged with dark scene structures are missed or biased; most are found.
        EXPECT_GE(matched, 160) << size;
        EXPECT_LT(median(err), 0.25f) << size;
      }
      // Spurious detections from the scene are allowed here (the reference removes them) but must be few.
      EXPECT_LT(static_cast<int>(d.size()) - matched, 40) << size;
    }
  }
}

TEST(Detector, SubpixelFitIsUnbiasedOnABackgroundGradient) {
  // Dark discs (radius 5, ink 85 % opaque over the scene, blurred) at sub-pixel positions over a steep
  // background gradient: the correlation peak of a fixed template is pulled down the gradient, the disc
  // fit with its background and contrast planes is not.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> frac(0.f, 1.f);
  const float radius = 5.f, blur = 0.8f;
  std::vector<cv::Point2f> truth;
  cv::Mat scene(240, 320, CV_32F);
  for (int y = 0; y < scene.rows; ++y)
    for (int x = 0; x < scene.cols; ++x) scene.at<float>(y, x) = 60.f + 0.5f * static_cast<float>(x) + 0.2f * y;
  for (int gy = 0; gy < 5; ++gy)
    for (int gx = 0; gx < 7; ++gx)
      truth.emplace_back(30.f + 40.f * static_cast<float>(gx) + frac(rng), 30.f + 40.f * static_cast<float>(gy) + frac(rng));
  const cv::Mat img = ink_discs(scene, truth, radius, blur);
  DetectorOptions fit_opts;
  fit_opts.marker_radius = radius;
  fit_opts.blur_sigma = blur;
  DetectorOptions peak_opts = fit_opts;
  peak_opts.subpixel_fit = false;
  peak_opts.radial_edges = false;
  const auto fit_err = refine_errors(img, truth, {0.7f, -0.5f}, fit_opts, radius);
  const auto peak_err = refine_errors(img, truth, {0.7f, -0.5f}, peak_opts, radius);
  ASSERT_EQ(fit_err.size(), truth.size());
  ASSERT_EQ(peak_err.size(), truth.size());
  std::printf("gradient: median error %.3f px (fit), %.3f px (correlation peak)\n", median(fit_err), median(peak_err));
  EXPECT_LT(median(fit_err), 0.03f);
  EXPECT_LT(*std::max_element(fit_err.begin(), fit_err.end()), 0.08f);
  EXPECT_GT(median(peak_err), 2.f * median(fit_err));
  // The blur measured on these markers.
  const float measured = MarkerDetector(fit_opts).estimate_blur(img, truth, radius);
  EXPECT_NEAR(measured, blur, 0.15f);
}

TEST(Detector, RadialEdgesAreUnbiasedBesideASceneEdge) {
  // Markers (radius 5, blurred) touched by a straight scene edge, bright on one side and dark on the other, at 0.9 to
  // 1.6 radii from their centres and in several directions (a checkered box behind the gel): the disc fit's plane
  // background cannot follow the step and is pulled; the radial edges compare the ink with the scene ray by ray.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> frac(0.f, 1.f);
  const float radius = 5.f, blur = 0.8f;
  cv::Mat scene(240, 320, CV_32F);
  std::vector<cv::Point2f> truth;
  for (int gy = 0; gy < 5; ++gy)
    for (int gx = 0; gx < 7; ++gx)
      truth.emplace_back(30.f + 40.f * static_cast<float>(gx) + frac(rng), 30.f + 40.f * static_cast<float>(gy) + frac(rng));
  // Each marker's cell gets its own edge: direction and distance from the marker's centre.
  for (int y = 0; y < scene.rows; ++y)
    for (int x = 0; x < scene.cols; ++x) {
      const int gx = std::clamp((x - 10) / 40, 0, 6), gy = std::clamp((y - 10) / 40, 0, 4);
      const auto k = static_cast<size_t>(gy * 7 + gx);
      const float th = 0.9f * static_cast<float>(k), dist = radius * (0.9f + 0.7f * static_cast<float>(k % 5) / 4.f);
      const float along = (static_cast<float>(x) - truth[k].x) * std::cos(th) + (static_cast<float>(y) - truth[k].y) * std::sin(th);
      scene.at<float>(y, x) = along > dist ? 60.f : 200.f;
    }
  const cv::Mat img = ink_discs(scene, truth, radius, blur);
  DetectorOptions radial;
  radial.marker_radius = radius;
  radial.blur_sigma = blur;
  DetectorOptions fit_only = radial;
  fit_only.radial_edges = false;
  const auto radial_err = refine_errors(img, truth, {0.4f, -0.3f}, radial, radius);
  const auto fit_err = refine_errors(img, truth, {0.4f, -0.3f}, fit_only, radius);
  ASSERT_EQ(radial_err.size(), truth.size());
  ASSERT_EQ(fit_err.size(), truth.size());
  const float radial_max = *std::max_element(radial_err.begin(), radial_err.end());
  const float fit_max = *std::max_element(fit_err.begin(), fit_err.end());
  std::printf("scene edge: median / max error %.3f / %.3f px (radial edges), %.3f / %.3f px (disc fit only)\n",
              median(radial_err), radial_max, median(fit_err), fit_max);
  EXPECT_LT(median(radial_err), median(fit_err));
  EXPECT_LT(radial_max, 0.5f * fit_max);
}

TEST(Detector, RadialEdgesTellARoundMarkerFromOtherSpots) {
  // The radial edges' circle fits a marker's edge closely and other dark spots of its size badly: Detection::edge_rms,
  // which the tracker's relaxed re-acquisition tests (TrackerOptions::relaxed_edge_rms, 0.06 r).
  const float radius = 5.f;
  cv::Mat scene(120, 160, CV_32F, cv::Scalar(170));
  const cv::Mat disc = ink_discs(scene, {{80.3f, 60.6f}}, radius, 0.8f);
  auto spot = [](auto draw) {
    cv::Mat img(120, 160, CV_8U, cv::Scalar(170));
    draw(img);
    cv::GaussianBlur(img, img, {0, 0}, 0.8);
    return img;
  };
  const cv::Mat square = spot([](cv::Mat& m) { cv::rectangle(m, cv::Point(76, 56), cv::Point(84, 64), cv::Scalar(32), -1); });
  const cv::Mat ellipse = spot([](cv::Mat& m) {
    cv::ellipse(m, cv::Point(80, 60), cv::Size(6, 4), 20.0, 0.0, 360.0, cv::Scalar(32), -1, cv::LINE_AA);
  });
  const cv::Mat merged = spot([](cv::Mat& m) {  // a marker-sized disc merged with a dark bar of the scene
    cv::circle(m, cv::Point(80, 60), 5, cv::Scalar(32), -1, cv::LINE_AA);
    cv::line(m, cv::Point(84, 50), cv::Point(90, 72), cv::Scalar(60), 3, cv::LINE_AA);
  });
  DetectorOptions o;
  o.marker_radius = radius;
  o.blur_sigma = 0.8f;
  const MarkerDetector det(o);
  const auto a = det.refine(disc, {81.f, 60.f}, 3.f, radius, true);
  ASSERT_TRUE(a);
  std::printf("edge circle: marker %d rays, R %.2f, rms %.3f px\n", a->edge_rays, a->edge_radius, a->edge_rms);
  EXPECT_GE(a->edge_rays, 20);
  EXPECT_NEAR(a->edge_radius, radius, 0.5f);
  EXPECT_LT(a->edge_rms, 0.01f * radius);
  auto rms_of = [&](const char* name, const cv::Mat& img) {
    const auto b = det.refine(img, {81.f, 60.f}, 3.f, radius, true);
    EXPECT_TRUE(b && b->edge_rays > 0) << name;
    if (!b) return 0.f;
    std::printf("edge circle: %s %d rays, R %.2f, rms %.3f px\n", name, b->edge_rays, b->edge_radius, b->edge_rms);
    return b->edge_rms;
  };
  EXPECT_GT(rms_of("ellipse 6 x 4", ellipse), 0.06f * radius);  // rejected
  EXPECT_GT(rms_of("square", square), 10.f * a->edge_rms);
  // A marker merged with a bar of the scene keeps most of its round edge: the bar's rays are dropped as outliers, and
  // the circle fits the rest (accepted: a marker touched by clutter is what the re-acquisition is for).
  EXPECT_LT(rms_of("disc merged with a bar", merged), 0.06f * radius);
}

TEST(Detector, RejectsBadImagesAndIgnoresEdges) {
  MarkerDetector det;
  EXPECT_THROW(det.detect(cv::Mat()), InvalidInput);
  EXPECT_THROW(det.detect(cv::Mat(10, 10, CV_32F)), InvalidInput);
  EXPECT_THROW(to_grey(cv::Mat(10, 10, CV_32FC3)), InvalidInput);
  // Dark stripes and a dark edge, no markers.
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(150));
  cv::line(img, {10, 30}, {300, 60}, cv::Scalar(20), 3);
  cv::line(img, {40, 200}, {60, 20}, cv::Scalar(10), 2);
  cv::rectangle(img, cv::Rect(200, 100, 120, 140), cv::Scalar(30), -1);
  EXPECT_LE(det.detect(img).size(), 2u);
  // Refine returns nothing for a flat patch.
  EXPECT_FALSE(det.refine(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), {160, 120}, 5, 3));
}

TEST(Tracker, ReferenceDropsMovingSceneSpotsAndKeepsMarkers) {
  synth::Scene s({320, 240}, 4);
  Pipeline p;
  for (int f = 0; f < 9; ++f) {
    auto r = p.process(s.render(synth::none(), {3 * f, 2 * f}, 1.f, 0.6f, 2.f, 10 + f));
    EXPECT_EQ(r.stats.status, TrackingStatus::NoReference);
  }
  auto r = p.process(s.render(synth::none(), {27, 18}, 1.f, 0.6f, 2.f, 19));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  const auto m = match_reference(p.tracker(), s);
  const int good = static_cast<int>(std::count_if(m.begin(), m.end(), [](int i) { return i >= 0; }));
  EXPECT_EQ(good, static_cast<int>(m.size())) << "spurious reference markers";
  EXPECT_GE(good, 130);
  // Each true marker at most once.
  auto sorted = m;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_NEAR(p.tracker().spacing(), 17.5f, 2.f);
}

// A static marker-sized spot of the scene a quarter spacing from the site of a marker the reference frames do not
// show (beside dark clutter, in the simulator) is steady and on the lattice (neighbours about a spacing away), and
// with no marker near it nothing suppresses it: it took the marker's place in the reference, and its track then
// sat a third of a spacing off the marker, a swap once the gel moved (the 320x240 acceptance run's rotational slips).
// Off the site its neighbours give it (TrackerOptions::lattice_fraction), it is dropped; the marker is adopted
// into the site once it is seen.
TEST(Tracker, ReferenceTakesNoSceneSpotOffTheLatticeSite) {
  synth::Scene s({320, 240}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[62] = 1;
  const cv::Point2f spot = s.reference[62] + cv::Point2f(4.f, 4.f);  // 5 px, 0.29 spacings
  const auto frame = [&](int f, const std::vector<uint8_t>& h, bool with_spot = true) {
    cv::Mat img = s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, h);
    if (with_spot) draw_spot(img, spot, s.radius, 12);
    return img;
  };
  const auto has_spot = [&](const MarkerTracker& t) {
    for (const auto& r : t.reference())
      if (std::hypot(r.x - spot.x, r.y - spot.y) < 1.5f) return true;
    return false;
  };
  for (float fraction : {0.f, 0.15f}) {
    PipelineOptions po;
    po.tracker.lattice_fraction = fraction;
    Pipeline p(po);
    for (int f = 0; f < 10; ++f) p.process(frame(f, hidden));
    ASSERT_TRUE(p.tracker().has_reference());
    if (fraction == 0.f) {
      EXPECT_TRUE(has_spot(p.tracker())) << "the scene's spot should pass the other reference tests";
      continue;
    }
    EXPECT_FALSE(has_spot(p.tracker())) << "the scene's spot is in the reference";
    const auto m = match_reference(p.tracker(), s);
    EXPECT_EQ(std::count(m.begin(), m.end(), -1), 0) << "spurious reference markers";
    EXPECT_GE(p.tracker().reference().size(), 170u);
    // The spot gone (the clutter moved off), the marker shown is adopted at its site.
    for (int f = 10; f < 24; ++f) p.process(frame(f, {}, false));
    const auto m2 = match_reference(p.tracker(), s, 0.5f);
    EXPECT_NE(std::find(m2.begin(), m2.end(), 62), m2.end()) << "marker 62 not adopted";
  }
}

namespace {
struct RunStats {
  float median_error = 0, max_error = 0;
  double max_rmse = 0;
  int min_tracked_margin = 1 << 30;  // expected - tracked, worst frame
};

RunStats run_contact(const synth::Scene& s, bool moving_scene) {
  Pipeline p;
  take_reference(p, s);
  EXPECT_TRUE(p.tracker().has_reference());
  const auto m = match_reference(p.tracker(), s);
  const auto grid = *p.grid();
  std::vector<float> err;
  RunStats out;
  out.min_tracked_margin = 0;
  for (int f = 0; f < 60; ++f) {
    const float a = static_cast<float>(f) / 59.f;
    const auto motion = synth::contact({170, 115}, 45, {8 * a, -4 * a}, 0.4f * a, 0.05f * a);
    const cv::Point2i bg = moving_scene ? cv::Point2i(f, f / 2) : cv::Point2i(0, 0);
    auto r = p.process(s.render(motion, bg, 1.f - 0.3f * a, 0.6f + 0.6f * a, 2.f, 300 + f));
    EXPECT_EQ(r.stats.status, TrackingStatus::Ok) << r.stats.message;
    out.min_tracked_margin = std::max(out.min_tracked_margin, r.stats.expected - r.stats.tracked);
    const auto& pos = p.tracker().positions();
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i] < 0) continue;
      const auto t = s.reference[static_cast<size_t>(m[i])] + motion(s.reference[static_cast<size_t>(m[i])]);
      err.push_back(std::hypot(pos[i].x - t.x, pos[i].y - t.y));
    }
    out.max_rmse = std::max(out.max_rmse, synth::rmse(r.field, s.truth(motion, grid)));
  }
  out.median_error = median(err);
  out.max_error = *std::max_element(err.begin(), err.end());
  std::printf("contact run: median error %.3f px, max error %.3f px, worst field RMSE %.3f px\n", out.median_error,
              out.max_error, out.max_rmse);
  return out;
}
}  // namespace

TEST(Tracker, TracksShearTwistAndPressWithSubpixelError) {
  // Plain scene behind the gel, brightness falling by 30 %, blur growing.
  synth::Scene s({320, 240}, 5, false);
  const auto r = run_contact(s, false);
  // Seen 2026-12-12 with the sub-pixel disc fit: median 0.138 px, max 1.07 px, worst field RMSE 0.257 px
  // (the correlation peak alone: 0.213, 0.97, 0.232; the fit's absolute error is lower, but on this
  // synthetic scene its per-frame displacement error is not: the worst field is 0.025 px worse).
  EXPECT_LT(r.median_error, 0.18f);
  EXPECT_LT(r.max_error, 1.5f);
  EXPECT_LT(r.max_rmse, 0.27);
  EXPECT_LE(r.min_tracked_margin, 2);
}

TEST(Tracker, KeepsIdentitiesOverAMovingClutteredScene) {
  synth::Scene s({320, 240}, 5, true);
  const auto r = run_contact(s, true);
  EXPECT_LT(r.median_error, 0.25f);
  EXPECT_LT(r.max_error, 0.5f * 17.5f) << "a track left its marker";
  EXPECT_LT(r.max_rmse, 1.0);
}

TEST(Tracker, FillsOccludedMarkersAndRecoversThem) {
  synth::Scene s({320, 240}, 6, false);
  Pipeline p;
  take_reference(p, s);
  const auto m = match_reference(p.tracker(), s);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  for (size_t i = 60; i < 66; ++i) hidden[i] = 1;  // a finger over a few markers
  const auto motion = synth::contact({160, 120}, 60, {3, 1});
  auto r = p.process(s.render(motion, {}, 1.f, 0.6f, 2.f, 1, hidden));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  int hidden_in_reference = 0;
  for (int i : m) hidden_in_reference += (i >= 60 && i < 66);
  EXPECT_GE(r.stats.filled, hidden_in_reference);
  const auto tracked = p.tracker().tracked();
  const auto checks = p.tracker().checks();  // the per-marker verdicts (diagnostics) agree with tracked()
  ASSERT_EQ(checks.size(), tracked.size());
  for (size_t i = 0; i < m.size(); ++i) {
    EXPECT_EQ(checks[i].check == MarkerCheck::Filled || checks[i].check == MarkerCheck::Lost, tracked[i] == 0) << i;
    if (m[i] >= 60 && m[i] < 66) {
      EXPECT_EQ(tracked[i], 0) << "hidden marker reported as tracked";
      const auto t = s.reference[static_cast<size_t>(m[i])] + motion(s.reference[static_cast<size_t>(m[i])]);
      EXPECT_LT(std::hypot(p.tracker().positions()[i].x - t.x, p.tracker().positions()[i].y - t.y), 1.0f);
    }
  }
  r = p.process(s.render(motion, {}, 1.f, 0.6f, 2.f, 2));
  for (size_t i = 0; i < m.size(); ++i) {
    if (m[i] >= 60 && m[i] < 66) {
      EXPECT_EQ(p.tracker().tracked()[i], 1) << "hidden marker not recovered";
    }
  }
}

// Markers hidden while the reference is taken (beside dark clutter, under a finger) join it once they are seen
// steadily on a still gel (TrackerOptions::adopt_markers), at their rest positions; the field is made with them.
TEST(Tracker, AdoptsMarkersMissingFromTheReference) {
  synth::Scene s({320, 240}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  for (size_t i : {61, 62, 100, 137}) hidden[i] = 1;
  Pipeline p;
  for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
  ASSERT_TRUE(p.tracker().has_reference());
  const size_t before = p.tracker().reference().size();
  for (int i : match_reference(p.tracker(), s)) EXPECT_TRUE(i < 0 || !hidden[static_cast<size_t>(i)]);
  const uint64_t version = p.tracker().reference_version(), markers = p.tracker().marker_set_version();
  std::vector<uint8_t> still_hidden(s.reference.size(), 0);
  still_hidden[137] = 1;  // never shown: never adopted, nothing else in its place
  FrameResult r;
  for (int f = 0; f < 14; ++f) r = p.process(s.render(synth::none(), {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 200 + f, still_hidden));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  EXPECT_EQ(p.tracker().reference().size(), before + 3);
  EXPECT_GT(p.tracker().marker_set_version(), markers);
  EXPECT_EQ(p.tracker().reference_version(), version);  // the same reference, extended: fields stay comparable
  EXPECT_EQ(r.stats.expected, static_cast<int>(before + 3));
  const auto m = match_reference(p.tracker(), s, 0.5f);
  for (size_t i : {61, 62, 100}) EXPECT_NE(std::find(m.begin(), m.end(), static_cast<int>(i)), m.end()) << i;
  EXPECT_EQ(std::find(m.begin(), m.end(), 137), m.end());
  // Then a press: the adopted markers are tracked like the others, and the field follows the motion.
  const auto motion = synth::contact({160, 120}, 60, {3, 1});
  r = p.process(s.render(motion, {30, -30}, 1.f, 0.6f, 2.f, 300, still_hidden));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  const auto ref = p.tracker().reference();
  for (size_t k = before; k < ref.size(); ++k) {
    ASSERT_GE(m[k], 0);
    const auto& rest = s.reference[static_cast<size_t>(m[k])];
    const cv::Point2f t = rest + motion(rest);
    EXPECT_EQ(p.tracker().tracked()[k], 1);
    EXPECT_LT(std::hypot(p.tracker().positions()[k].x - t.x, p.tracker().positions()[k].y - t.y), 0.5f);
  }
  const auto truth = interpolate_field(s.reference, s.positions(motion), {}, *p.grid());
  EXPECT_LT(synth::rmse(r.field, truth), 0.3);
}

// The adoption also runs on a slightly displaced gel (neighbours moved less than adopt_still_px x width/640 from
// their reference in median, 1 px at 320x240): the rest estimate subtracts their displacement. A gel shifted by
// 0.85 px, uniformly: adopted with the default 2.0, not with the previous 1.5 (0.75 px). (The adoption on a moving gel,
// adopt_moving_frames, would take it on a gel that is not still too: off here.)
TEST(Tracker, AdoptsMarkersOnASlightlyDisplacedGel) {
  synth::Scene s({320, 240}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[62] = 1;
  const auto shift = [](cv::Point2f) { return cv::Point2f(0.85f, 0.f); };
  for (float still : {1.5f, 2.0f}) {
    PipelineOptions po;
    po.tracker.adopt_still_px = still;
    po.tracker.adopt_moving_frames = 0;
    Pipeline p(po);
    for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
    ASSERT_TRUE(p.tracker().has_reference());
    const size_t before = p.tracker().reference().size();
    for (int f = 0; f < 14; ++f) p.process(s.render(shift, {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 200 + f));
    const auto m = match_reference(p.tracker(), s, 0.5f);
    const bool adopted = std::find(m.begin(), m.end(), 62) != m.end();
    EXPECT_EQ(adopted, still == 2.0f) << "adopt_still_px " << still;
    EXPECT_EQ(p.tracker().reference().size(), before + (adopted ? 1 : 0));
  }
}

// A marker hidden while the reference was taken and then seen clearly is adopted after adopt_fast_frames (5) frames
// when its rest estimates stay within adopt_fast_px (0.5 px) of their mean, not after reference_frames (10): each
// frame earlier is a frame it is tracked. One whose estimates drift (a position biased by clutter sliding past it, or
// a scene spot: 0.3 px per frame here) still waits for the 10-frame test, which it does not pass in 6 frames.
TEST(Tracker, AdoptsASteadyMarkerAfterFiveFrames) {
  synth::Scene s({320, 240}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[62] = 1;
  const cv::Point2f at = s.reference[62];
  for (float drift : {0.f, 0.3f}) {
    for (int fast : {0, 5}) {
      PipelineOptions po;
      po.tracker.adopt_fast_frames = fast;
      po.tracker.adopt_near_frames = 0;  // the 3-frame adoption on the site: AdoptsAMarkerOnItsSiteAfterThreeFrames
      Pipeline p(po);
      for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
      ASSERT_TRUE(p.tracker().has_reference());
      const size_t before = p.tracker().reference().size();
      const auto m0 = match_reference(p.tracker(), s);
      ASSERT_EQ(std::find(m0.begin(), m0.end(), 62), m0.end());
      for (int f = 0; f < 6; ++f) {
        const float dx = drift * static_cast<float>(f);
        const auto motion = [at, dx](cv::Point2f q) {
          return std::hypot(q.x - at.x, q.y - at.y) < 1.f ? cv::Point2f(dx, 0.f) : cv::Point2f(0.f, 0.f);
        };
        p.process(s.render(motion, {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 200 + f));
      }
      const auto m = match_reference(p.tracker(), s, 0.5f);
      const bool adopted = std::find(m.begin(), m.end(), 62) != m.end();
      EXPECT_EQ(adopted, fast == 5 && drift == 0.f) << "adopt_fast_frames " << fast << ", drift " << drift;
      EXPECT_EQ(p.tracker().reference().size(), before + (adopted ? 1 : 0)) << fast << " " << drift;
    }
  }
}

// A steady, marker-like spot of the scene in a hole of the lattice, 6 px (0.17 spacings) beside the site of the marker
// hidden there (within the 0.2 spacings the hole's search accepts), is not adopted: the adopted rest position must
// lie on its lattice site like the reference markers' (lattice_fraction, 0.15 spacings); with that off it is.
TEST(Tracker, AdoptsAMarkerOnItsSiteAfterThreeFrames) {
  // A marker hidden while the reference is taken, then shown still on its lattice site: adopted after 3 frames with
  // adopt_near_frames, not without (adopt_fast_frames needs 5); shown drifting 0.5 px per frame (rest estimates 0.5 px
  // from their mean, beyond adopt_near_px) it is not adopted in 4 frames. (A marker-sized spot 0.15 spacings beside the
  // site is not adopted at all: AdoptsNoSceneSpotBesideTheLatticeSite.)
  synth::Scene s({320, 240}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[62] = 1;
  const cv::Point2f at = s.reference[62];
  for (float drift : {0.f, 0.5f}) {
    for (int near : {3, 0}) {
      PipelineOptions po;
      po.tracker.adopt_near_frames = near;
      Pipeline p(po);
      for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
      ASSERT_TRUE(p.tracker().has_reference());
      const auto m0 = match_reference(p.tracker(), s);
      ASSERT_EQ(std::find(m0.begin(), m0.end(), 62), m0.end());
      bool adopted = false;
      int frames = 0;
      for (int f = 0; f < 4 && !adopted; ++f) {
        const float dx = drift * static_cast<float>(f);
        const auto motion = [at, dx](cv::Point2f q) {
          return std::hypot(q.x - at.x, q.y - at.y) < 1.f ? cv::Point2f(dx, 0.f) : cv::Point2f(0.f, 0.f);
        };
        p.process(s.render(motion, {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 300 + f));
        const auto m = match_reference(p.tracker(), s, 0.5f);
        adopted = std::find(m.begin(), m.end(), 62) != m.end();
        frames = f + 1;
      }
      EXPECT_EQ(adopted, near == 3 && drift == 0.f) << "adopt_near_frames " << near << ", drift " << drift;
      if (adopted) {
        EXPECT_EQ(frames, 3);
      }
    }
  }
}

TEST(Tracker, AdoptsNoSceneSpotBesideTheLatticeSite) {
  synth::Scene s({640, 480}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[62] = 1;
  // Marker 62: row 4, column 2 of the 15 x 12 lattice; its site without the scatter (synth::Scene).
  const cv::Point2f site(319.5f + (2 - 7) * 41.f, 239.5f + (4 - 5.5f) * 35.f);
  const cv::Point2f spot = site + cv::Point2f(6.f, 0.f);
  const auto frame = [&](int f, bool with_spot) {
    cv::Mat img = s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden);
    if (with_spot) draw_spot(img, spot, 6.f, 20);  // marker-sized
    return img;
  };
  for (float lattice : {0.15f, 0.f}) {
    PipelineOptions po;
    po.tracker.lattice_fraction = lattice;
    Pipeline p(po);
    for (int f = 0; f < 10; ++f) p.process(frame(f, false));
    ASSERT_TRUE(p.tracker().has_reference());
    const size_t before = p.tracker().reference().size();
    for (int f = 10; f < 24; ++f) p.process(frame(f, true));
    const auto ref = p.tracker().reference();
    bool spot_adopted = false;
    for (size_t k = before; k < ref.size(); ++k)
      spot_adopted = spot_adopted || std::hypot(ref[k].x - spot.x, ref[k].y - spot.y) < 2.f;
    EXPECT_EQ(spot_adopted, lattice == 0.f) << "lattice_fraction " << lattice;
    if (lattice > 0) {
      EXPECT_EQ(ref.size(), before);
    }
  }
}

// A marker hidden while the reference was taken and shown only once a contact is moving the gel around it (the
// still-gel adoption never sees it) is adopted on the moving gel (TrackerOptions::adopt_moving_frames): found where its
// neighbours' fit moves its lattice site, with steady rest estimates, in 3 frames; its reference within 0.5 px of the
// truth, and tracked. With the option off it is not. A static marker-sized spot of the scene at a hidden marker's site,
// under a gel that moves 1 px per frame, drifts against the fit: not adopted.
TEST(Tracker, AdoptsAMarkerOnAMovingGel) {
  synth::Scene s({320, 240}, 6, false);
  const size_t target = 62, other = 97;  // rows 4 and 6, columns 2 and 7
  const cv::Point2f at = s.reference[target];
  for (int frames : {3, 0}) {
    PipelineOptions po;
    po.tracker.adopt_moving_frames = frames;
    Pipeline p(po);
    std::vector<uint8_t> hidden(s.reference.size(), 0);
    hidden[target] = hidden[other] = 1;
    for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
    ASSERT_TRUE(p.tracker().has_reference());
    const auto m0 = match_reference(p.tracker(), s);
    ASSERT_EQ(std::find(m0.begin(), m0.end(), static_cast<int>(target)), m0.end());
    const size_t before = p.tracker().reference().size();
    std::vector<uint8_t> still_hidden(s.reference.size(), 0);
    still_hidden[other] = 1;
    const cv::Point2f spot = s.reference[other];
    synth::Motion motion;
    for (int f = 0; f < 8; ++f) {
      const float u = 1.5f + static_cast<float>(f);  // neighbours moved 1.3 px and more: never still
      const auto press = synth::contact(at + cv::Point2f(6.f, 4.f), 30.f, {u, 0.4f * u});
      const auto slide = synth::contact(spot, 30.f, {0.f, u});
      motion = [=](cv::Point2f q) { return press(q) + slide(q); };
      cv::Mat img = s.render(motion, {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 200 + f, still_hidden);
      draw_spot(img, spot, s.radius, 20);
      p.process(img);
    }
    const auto& t = p.tracker();
    const auto m = match_reference(t, s, 0.5f);
    const auto it = std::find(m.begin(), m.end(), static_cast<int>(target));
    EXPECT_EQ(it != m.end(), frames > 0) << "adopt_moving_frames " << frames;
    EXPECT_EQ(t.reference().size(), before + (frames > 0 ? 1 : 0)) << "adopt_moving_frames " << frames;
    if (it != m.end()) {
      const auto k = static_cast<size_t>(it - m.begin());
      const cv::Point2f truth = at + motion(at);
      EXPECT_EQ(t.tracked()[k], 1);
      EXPECT_LT(std::hypot(t.positions()[k].x - truth.x, t.positions()[k].y - truth.y), 0.5f);
    }
  }
}

// Two rows of the lattice hidden while the reference was taken (the top two, by dark scene clutter) lie beyond the
// reference lattice's edge, where there are no holes: with TrackerOptions::adopt_outer the sites one step beyond it are
// holes too, and so are the sites one step beyond the markers adopted there: shown on the still gel, the second row is
// adopted, then the top row; without, none.
TEST(Tracker, AdoptsHiddenRowsBeyondTheLatticeEdge) {
  synth::Scene s({320, 240}, 6, false);
  for (bool outer : {true, false}) {
    PipelineOptions po;
    po.tracker.adopt_outer = outer;
    Pipeline p(po);
    std::vector<uint8_t> hidden(s.reference.size(), 0);
    for (size_t i = 0; i < 30; ++i) hidden[i] = 1;  // rows 0 and 1
    for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
    ASSERT_TRUE(p.tracker().has_reference());
    const size_t before = p.tracker().reference().size();
    for (int f = 0; f < 14; ++f) p.process(s.render(synth::none(), {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 200 + f));
    const auto m = match_reference(p.tracker(), s, 1.f);  // the corner, at the image's edge, is 0.57 px off
    int row0 = 0, row1 = 0;
    for (int i : m) {
      row0 += i >= 0 && i < 15;
      row1 += i >= 15 && i < 30;
    }
    if (outer) {
      EXPECT_GE(row1, 13) << "of the 15 markers of the second row adopted";
      EXPECT_GE(row0, 12) << "of the 15 markers of the top row adopted";
    } else {
      EXPECT_EQ(row0 + row1, 0);
    }
    EXPECT_EQ(std::count(m.begin(), m.end(), -1), 0) << "a reference marker that stands for no marker";
    EXPECT_EQ(p.tracker().reference().size(), before + static_cast<size_t>(row0 + row1));
  }
}

// A marker under a sharp tip moves far from where its neighbours' fit puts it: here 16 px (0.47 spacings) while its
// ring of neighbours is pushed 12 px outward (the tip's indentation) and the markers beyond stand. Lost at rest (hidden
// for a few frames, and while the tip presses in), it is out of the tracking's search (search_fraction, 0.3 spacings
// about the fit) for good; the wide search (wide_fraction) finds it, the only free well-correlated blob near the fit,
// follows it for wide_frames frames and gives the track back, and the field is made with it. With the wide search off
// it stays filled. A marker-sized spot of the scene as far from a hidden marker's fit on a gel that only slid (its
// neighbours' residuals small: nothing excuses a marker that far off) is not taken.
TEST(Tracker, WideSearchFindsAMarkerFarFromItsNeighboursFit) {
  synth::Scene s({640, 480}, 6, false);
  const size_t tip = 97;  // row 6, column 7: the middle of the lattice
  const cv::Point2f at = s.reference[tip];
  const cv::Point2f moved(-12.f, 11.f);
  const auto press = [at, moved](float k) {
    return [at, moved, k](cv::Point2f q) {
      const cv::Point2f d = q - at;
      const float l = std::hypot(d.x, d.y);
      if (l < 1.f) return k * moved;
      return l < 60.f ? (k * 12.f / l) * d : cv::Point2f(0.f, 0.f);
    };
  };
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[tip] = 1;
  double rmse[2] = {0, 0};
  for (float wide : {0.75f, 0.f}) {
    TrackerOptions o;
    o.wide_fraction = wide;
    const auto ref = referenced(s, o);
    Pipeline& p = *ref.pipeline;
    ASSERT_GE(ref.index_of(tip), 0);
    const auto k = static_cast<size_t>(ref.index_of(tip));
    // Hidden at rest, then while the tip presses in (6 frames), then shown where the press left it.
    for (int f = 0; f < 9; ++f) {
      p.process(s.render(press(std::clamp(static_cast<float>(f - 2) / 6.f, 0.f, 1.f)), {10 + f, -10 - f}, 1.f, 0.6f,
                         2.f, 200 + f, hidden));
    }
    EXPECT_EQ(p.tracker().tracked()[k], 0);
    FrameResult r;
    int first = -1;
    for (int f = 0; f < 6; ++f) {
      r = p.process(s.render(press(1.f), {19 + f, -19 - f}, 1.f, 0.6f, 2.f, 300 + f));
      if (first < 0 && p.tracker().tracked()[k]) {
        first = f;
        EXPECT_EQ(p.tracker().checks()[k].check, MarkerCheck::Wide);
      }
    }
    const cv::Point2f truth = at + moved;
    const float e = std::hypot(p.tracker().positions()[k].x - truth.x, p.tracker().positions()[k].y - truth.y);
    if (wide > 0) {
      EXPECT_EQ(first, o.wide_frames - 1);  // found in the first frame it shows, taken in the wide_frames-th
      EXPECT_EQ(p.tracker().tracked()[k], 1);
      EXPECT_LT(e, 0.5f);
    } else {
      EXPECT_EQ(first, -1);
      EXPECT_GT(e, 10.f);
    }
    const auto truth_field = interpolate_field(s.reference, s.positions(press(1.f)), {}, *p.grid());
    rmse[wide > 0 ? 0 : 1] = synth::rmse(r.field, truth_field);
  }
  EXPECT_LT(rmse[0], 0.6 * rmse[1]) << "with " << rmse[0] << " px, without " << rmse[1] << " px";
  // The same offset on a slid gel: a scene spot there, the marker hidden all along.
  const auto slide = [](cv::Point2f) { return cv::Point2f(5.f, 3.f); };
  const cv::Point2f spot = at + slide(at) + moved;
  Pipeline p;
  take_reference(p, s);
  const auto m = match_reference(p.tracker(), s);
  const auto k = static_cast<size_t>(std::find(m.begin(), m.end(), static_cast<int>(tip)) - m.begin());
  ASSERT_LT(k, m.size());
  for (int f = 0; f < 10; ++f) {
    cv::Mat img = s.render(slide, {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 400 + f, hidden);
    draw_spot(img, spot, 6.f, 20);
    p.process(img);
    EXPECT_EQ(p.tracker().tracked()[k], 0) << f;
  }
  EXPECT_LT(std::hypot(p.tracker().positions()[k].x - (at.x + 5.f), p.tracker().positions()[k].y - (at.y + 3.f)), 1.f);
}

// A band of markers moving together, faster than the gel around it (a rolling edge along the lattice's diagonal: its
// markers slide 4 px per frame along it over 4 frames while the rest of the gel creeps 0.3 px per frame): each band
// marker ends 16 px off its neighbours' fit (a step in the field no local fit follows; its 6 nearest neighbours are
// off the band, their residuals small), with a step that disagrees with theirs (not "kept"): it would be counted lost,
// but at least coherent_neighbours (2) of its 12 nearest, the band's diagonal neighbours, move with it, so it is kept
// and measured. With coherent_neighbours 0 the band is lost. A single marker moving alone like that is lost either way.
TEST(Tracker, KeepsABandOfMarkersMovingTogether) {
  synth::Scene s({640, 480}, 6, false);
  // Markers (row 6 + k, column 7 + k), k = -4..4: the diagonal through the lattice's middle.
  const auto on_band = [](int i) { return i % 15 - 7 == i / 15 - 6 && std::abs(i / 15 - 6) <= 4; };
  const cv::Point2f along(41.f / 54.f, 35.f / 54.f);
  const size_t alone = 41;  // row 2, column 11: off the band
  const auto motion = [&](int t) {
    std::vector<cv::Point2f> u(s.reference.size(), {0.3f * static_cast<float>(t), 0.f});
    for (size_t i = 0; i < u.size(); ++i)
      if (on_band(static_cast<int>(i)) || i == alone) u[i] += 4.f * static_cast<float>(std::min(t, 4)) * along;
    return synth::per_marker(s, u, u[0]);
  };
  for (int coherent : {2, 0}) {
    TrackerOptions o;
    o.coherent_neighbours = coherent;
    const auto [pp, m] = referenced(s, o);
    Pipeline& p = *pp;
    for (int t = 1; t <= 6; ++t) p.process(s.render(motion(t), {10 + t, -10 - t}, 1.f, 0.6f, 2.f, 200 + t));
    const auto truth = s.positions(motion(6));
    int band = 0, band_tracked = 0;
    for (size_t k = 0; k < m.size(); ++k) {
      if (m[k] < 0) continue;
      const auto j = static_cast<size_t>(m[k]);
      if (j == alone) {
        EXPECT_EQ(p.tracker().tracked()[k], 0) << "coherent " << coherent;
      }
      if (!on_band(m[k])) continue;
      ++band;
      const cv::Point2f e = p.tracker().positions()[k] - truth[j];
      band_tracked += p.tracker().tracked()[k] && std::hypot(e.x, e.y) < 0.5f;
    }
    ASSERT_GE(band, 8);
    if (coherent > 0) {
      EXPECT_GE(band_tracked, band - 2) << "of " << band;  // the band's two ends have one band neighbour only
    } else {
      EXPECT_LE(band_tracked, 2) << "of " << band;
    }
  }
}

TEST(Tracker, LosesTracksBeyondTheGelsReach) {
  // A 3 x 3 block of markers (rows 4-6, columns 6-8) slides down 5 px a frame, 80 px in 16 frames, into rows 7-9,
  // whose markers are hidden (as under a dark object behind the gel): the block moves together, so the consistency
  // check keeps it (KeepsABandOfMarkersMovingTogether). No gel's marker moves 2 spacings: beyond
  // max_displacement_fraction (1.5 spacings) the tracks are lost, and no estimate goes beyond it.
  synth::Scene s({640, 480}, 6, false);
  const auto in_block = [](size_t i) { return i / 15 >= 4 && i / 15 <= 6 && i % 15 >= 6 && i % 15 <= 8; };
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  for (size_t i = 0; i < hidden.size(); ++i) hidden[i] = i / 15 >= 7 && i / 15 <= 9 && i % 15 >= 6 && i % 15 <= 8;
  const auto motion = [&](int t) {
    std::vector<cv::Point2f> u(s.reference.size(), {0.f, 0.f});
    for (size_t i = 0; i < u.size(); ++i)
      if (in_block(i)) u[i] = {0.f, 5.f * static_cast<float>(t)};
    return synth::per_marker(s, std::move(u));
  };
  for (float bound : {0.f, 1.5f}) {
    TrackerOptions o;
    o.max_displacement_fraction = bound;
    const auto [pp, m] = referenced(s, o);
    Pipeline& p = *pp;
    for (int t = 1; t <= 16; ++t) p.process(s.render(motion(t), {}, 1.f, 0.6f, 2.f, 300 + t, hidden));
    const auto& trk = p.tracker();
    const float reach = 1.5f * trk.spacing();
    int block = 0, beyond = 0;
    float farthest = 0.f;
    for (size_t k = 0; k < m.size(); ++k) {
      const cv::Point2f d = trk.positions()[k] - trk.reference()[k];
      farthest = std::max(farthest, std::hypot(d.x, d.y));
      if (m[k] < 0 || !in_block(static_cast<size_t>(m[k]))) continue;
      ++block;
      beyond += trk.tracked()[k] && std::hypot(d.x, d.y) > reach;
    }
    ASSERT_EQ(block, 9);
    ASSERT_GT(80.f, reach);
    TrackerOptions bad;
    bad.max_displacement_fraction = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(MarkerTracker{bad}, InvalidInput);
    bad.max_displacement_fraction = -1.f;
    EXPECT_THROW(MarkerTracker{bad}, InvalidInput);
    if (bound == 0.f) {
      EXPECT_GE(beyond, 5) << "without the bound the block is followed 80 px";
    } else {
      // (A lost block marker searched at its site may take the block's marker now beside it: within reach.)
      EXPECT_EQ(beyond, 0);
      EXPECT_LE(farthest, reach + 0.01f);
    }
  }
}

TEST(Tracker, CoveredSensorThenRecovery) {
  synth::Scene s({320, 240}, 7, false);
  Pipeline p;
  take_reference(p, s);
  const auto motion = synth::contact({160, 120}, 60, {2, 0});
  auto before = p.process(s.render(motion));
  ASSERT_EQ(before.stats.status, TrackingStatus::Ok);
  const cv::Mat dark(240, 320, CV_8UC1, cv::Scalar(12));
  for (int i = 0; i < 5; ++i) {
    auto r = p.process(dark);
    EXPECT_EQ(r.stats.status, TrackingStatus::Covered);
    EXPECT_EQ(r.field, before.field) << "a covered sensor holds the last field";
  }
  auto r = p.process(s.render(motion, {}, 1.f, 0.6f, 2.f, 9));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  EXPECT_EQ(r.stats.tracked, r.stats.expected);
}

TEST(Tracker, BadInputGivesStatusAndChangesNothing) {
  synth::Scene s({320, 240}, 8);
  Pipeline p;
  auto r = p.process(cv::Mat());
  EXPECT_EQ(r.stats.status, TrackingStatus::BadInput);
  EXPECT_EQ(r.field.rows, 30);
  take_reference(p, s);
  const auto good = p.process(s.render(synth::none()));
  ASSERT_EQ(good.stats.status, TrackingStatus::Ok);
  for (const cv::Mat& bad :
       {cv::Mat(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(1)), cv::Mat(480, 640, CV_8UC1), cv::Mat(4, 4, CV_8UC1)}) {
    r = p.process(bad);
    EXPECT_EQ(r.stats.status, TrackingStatus::BadInput);
    EXPECT_FALSE(r.stats.message.empty());
  }
  // BGR of the right size is fine.
  cv::Mat bgr;
  cv::cvtColor(s.render(synth::none()), bgr, cv::COLOR_GRAY2BGR);
  r = p.process(bgr);
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  // As good as the grey frame (the reference may hold a marker beside clutter, found by completing the
  // lattice, that the strict per-frame tests miss in this scene; it is filled then, in both).
  EXPECT_EQ(r.stats.tracked, good.stats.tracked);
  EXPECT_GE(r.stats.tracked, r.stats.expected - 1);
}

TEST(Tracker, SuddenJumpIsReportedAndRecovered) {
  synth::Scene s({320, 240}, 9, false);
  Pipeline p;
  take_reference(p, s);
  const auto m = match_reference(p.tracker(), s);
  // The whole marker set jumps by 9 px (half a pitch: tracking alone cannot follow).
  const auto shift = [](cv::Point2f) { return cv::Point2f(9, 4); };
  auto r = p.process(s.render(shift));
  EXPECT_EQ(r.stats.status, TrackingStatus::Jump) << r.stats.message;
  r = p.process(s.render(shift, {}, 1.f, 0.6f, 2.f, 3));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  EXPECT_GE(r.stats.tracked, r.stats.expected - 10);
  int right = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    if (m[i] < 0) continue;
    const auto t = s.reference[static_cast<size_t>(m[i])] + cv::Point2f(9, 4);
    right += std::hypot(p.tracker().positions()[i].x - t.x, p.tracker().positions()[i].y - t.y) < 0.5f;
  }
  EXPECT_GE(right, static_cast<int>(m.size()) - 10);
}

TEST(Tracker, ReReferenceOnCommand) {
  synth::Scene s({320, 240}, 10);
  Pipeline p;
  take_reference(p, s);
  const auto motion = synth::contact({160, 120}, 50, {4, 0});
  auto r = p.process(s.render(motion));
  float maxd = 0;
  for (float v : r.field.dx) maxd = std::max(maxd, v);
  EXPECT_GT(maxd, 2.f);
  const auto v0 = p.tracker().reference_version();
  p.request_reference();
  for (int f = 0; f < 10; ++f) r = p.process(s.render(motion, {}, 1.f, 0.6f, 2.f, 50 + f));
  EXPECT_EQ(p.tracker().reference_version(), v0 + 1);
  r = p.process(s.render(motion, {}, 1.f, 0.6f, 2.f, 77));
  maxd = 0;
  for (float v : r.field.dx) maxd = std::max(maxd, std::abs(v));
  EXPECT_LT(maxd, 0.3f);
}

// A thin edge pressed into the gel along a vertical line pushes the two sides apart (+-a px); sliding across the gel
// at 2 px per frame, it passes over a column of markers every 10 frames, and each flips from one side's displacement
// to the other's in one frame (2a px, 0.7 spacings at a = 7, 320x240). The constant-velocity prediction and the fit
// of neighbours straddling the crease both miss such a marker by about a; it is searched where its found neighbours'
// own displacements put it and kept when displaced like those of one side (TrackerOptions::neighbour_ncc).
TEST(Tracker, FollowsMarkersAcrossASlidingCrease) {
  synth::Scene s({320, 240}, 6, false);
  const auto crease = [](float x0, float a) {
    return [=](cv::Point2f q) {
      const float d = q.x - x0, ad = std::abs(d);
      const float m = ad < 1.f ? ad : std::exp(-(ad - 1.f) / 60.f);
      return cv::Point2f(std::copysign(a * m, d), 0.f);
    };
  };
  struct Result {
    int crossed = 0, followed = 0;
    float worst = 0.f;
  };
  const auto run = [&](float neighbour_ncc) {
    PipelineOptions po;
    po.tracker.neighbour_ncc = neighbour_ncc;
    Pipeline p(po);
    // The edge is pressed first (the reference is the undeformed gel), then slides right by 40 px.
    take_reference(p, s);
    const auto m = match_reference(p.tracker(), s);
    for (int f = 0; f <= 6; ++f) p.process(s.render(crease(131.f, 7.f * static_cast<float>(f) / 6.f), {}, 1.f, 0.6f, 2.f, 300 + f));
    Result r;
    for (int f = 1; f <= 20; ++f) {
      const float x0 = 131.f + 2.f * static_cast<float>(f);
      const auto motion = crease(x0, 7.f);
      p.process(s.render(motion, {}, 1.f, 0.6f, 2.f, 400 + f));
      for (size_t i = 0; i < m.size(); ++i) {
        if (m[i] < 0 || !p.tracker().tracked()[i]) continue;
        const auto t = s.reference[static_cast<size_t>(m[i])] + motion(s.reference[static_cast<size_t>(m[i])]);
        r.worst = std::max(r.worst, std::hypot(p.tracker().positions()[i].x - t.x, p.tracker().positions()[i].y - t.y));
      }
    }
    // The markers the edge passed over, at the end: tracked and on their marker.
    const auto motion = crease(171.f, 7.f);
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i] < 0) continue;
      const auto& ref = s.reference[static_cast<size_t>(m[i])];
      if (ref.x < 131.f || ref.x > 171.f) continue;
      ++r.crossed;
      const auto t = ref + motion(ref);
      if (p.tracker().tracked()[i] &&
          std::hypot(p.tracker().positions()[i].x - t.x, p.tracker().positions()[i].y - t.y) < 1.f)
        ++r.followed;
    }
    return r;
  };
  const Result on = run(0.9f), off = run(0.f);
  std::printf("crossed %d: followed %d with neighbour_ncc 0.9, %d without; worst tracked error %.2f / %.2f px\n",
              on.crossed, on.followed, off.followed, on.worst, off.worst);
  ASSERT_GE(on.crossed, 20);
  EXPECT_GE(on.followed, on.crossed - 1);
  EXPECT_LT(on.worst, 0.5f * 17.f) << "a track left its marker";
  EXPECT_LT(off.followed, on.followed);
}

// A corner marker of the lattice whose row neighbour is hidden while the reference is taken has one neighbour about a
// spacing away (the column's) instead of the two the lattice test asks for; it lies one lattice step from that
// neighbour, so it stays in the reference (TrackerOptions::readmit_fraction); with that off it is dropped.
TEST(Tracker, ReferenceKeepsACornerMarkerBesideAHiddenOne) {
  synth::Scene s({320, 240}, 6, false);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[1] = 1;  // row 0, column 1: the corner (row 0, column 0) keeps only row 1's marker at one spacing
  for (float readmit : {0.1f, 0.f}) {
    PipelineOptions po;
    po.tracker.readmit_fraction = readmit;
    Pipeline p(po);
    for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
    ASSERT_TRUE(p.tracker().has_reference());
    const auto m = match_reference(p.tracker(), s);
    const bool corner = std::find(m.begin(), m.end(), 0) != m.end();
    EXPECT_EQ(corner, readmit > 0) << "readmit_fraction " << readmit;
    EXPECT_EQ(std::find(m.begin(), m.end(), 1), m.end()) << "the hidden marker is in the reference";
    EXPECT_EQ(std::count(m.begin(), m.end(), -1), 0) << "a reference marker that stands for no marker";
  }
}

// A dark bar of the scene touching a tracked marker (the ring around the dot as dark as the ink) fails the detector's
// shape tests; the marker's identity is known, so it is found again with the relaxed tests near its prediction
// (TrackerOptions::relaxed_tracking): tracked, but left out of the field (its neighbours' fit in field_positions()).
namespace {
// Scene marker `target` hidden in frames 1-3 (its track lost), then shown again with `clutter` drawn over each frame
// from frame 4 to 8: the frames of those 5 in which it is tracked (within 1 px of its marker, else a failure).
int tracked_after_loss(const synth::Scene& s, size_t target, const TrackerOptions& o, uint64_t seed,
                       const std::function<void(cv::Mat&, cv::Point2f)>& clutter) {
  const auto ref = referenced(s, o);
  Pipeline& p = *ref.pipeline;
  EXPECT_GE(ref.index_of(target), 0);
  if (ref.index_of(target) < 0) return -1;
  const auto i = static_cast<size_t>(ref.index_of(target));
  const cv::Point2f at = s.reference[target];
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  int tracked = 0;
  for (int f = 0; f < 9; ++f) {
    hidden[target] = f >= 1 && f <= 3;
    cv::Mat img = s.render(synth::none(), {}, 1.f, 0.6f, 2.f, seed + static_cast<uint64_t>(f), hidden);
    if (f >= 4) clutter(img, at);
    p.process(img);
    if (f >= 1 && f <= 3) {
      EXPECT_FALSE(p.tracker().tracked()[i]) << "hidden, frame " << f;
    }
    if (f < 4 || !p.tracker().tracked()[i]) continue;
    ++tracked;
    const auto pos = p.tracker().positions()[i];
    EXPECT_LT(std::hypot(pos.x - at.x, pos.y - at.y), 1.f) << "frame " << f;
  }
  return tracked;
}
}  // namespace

TEST(Tracker, ReacquiresALostMarkerTouchedByClutter) {
  // A marker hidden for three frames (lost), then back with a short dark bar touching it (8 px long, 1.5 px from its
  // edge), which the detector's strict tests reject: with relaxed_edge_rms the relaxed tests find it again (its round
  // edge fits a circle, 16 rays or more agreeing), without it the track waits for a frame the strict tests accept.
  synth::Scene s({320, 240}, 6, false);
  for (float edge_rms : {0.06f, 0.f}) {
    TrackerOptions o;
    o.relaxed_edge_rms = edge_rms;
    const int tracked = tracked_after_loss(s, 62, o, 600, [&](cv::Mat& img, cv::Point2f at) {
      cv::line(img, cv::Point(cvRound(at.x + s.radius + 1.5f), cvRound(at.y - 4)),
               cv::Point(cvRound(at.x + s.radius + 1.5f), cvRound(at.y + 4)), cv::Scalar(60), 3, cv::LINE_AA);
    });
    std::printf("relaxed_edge_rms %.2f: tracked again in %d of 5 frames\n", edge_rms, tracked);
    if (edge_rms > 0) {
      EXPECT_EQ(tracked, 5);
    } else {
      EXPECT_LT(tracked, 5);
    }
  }
}

TEST(Tracker, ReacquiresALostMarkerUnderClutterWhereItsNeighboursPutIt) {
  // A marker hidden for three frames (lost, filled from its neighbours), then back with a dark block (grey 40) over 1 px
  // of its right edge: the relaxed tests find it (correlation about 0.43, through DetectorOptions::edge_ncc) with 13 of
  // 24 rays agreeing at 0.01 r, too few for the re-acquisition's 16; within half a radius of where its neighbours put
  // it, relaxed_near_fraction takes it, and without that the track waits while the block stays.
  synth::Scene s({320, 240}, 6, false);
  for (float near : {0.5f, 0.f}) {
    TrackerOptions o;
    o.relaxed_near_fraction = near;
    const int tracked = tracked_after_loss(s, 62, o, 800, [&](cv::Mat& img, cv::Point2f at) {
      cv::rectangle(img, cv::Rect(cvRound(at.x + s.radius - 1.f), cvRound(at.y - 3 * s.radius), 5, cvRound(6 * s.radius)),
                    cv::Scalar(40), -1);
    });
    std::printf("relaxed_near_fraction %.1f: tracked again in %d of 5 frames\n", near, tracked);
    if (near > 0) {
      EXPECT_EQ(tracked, 5);
    } else {
      EXPECT_EQ(tracked, 0);
    }
  }
}

TEST(Tracker, KeepsNoTrackOnASceneDotLargerThanItsMarker) {
  // The gel slides 0.8 px per frame; a marker is hidden, and a round dark dot of the scene, 15 % larger, starts on it
  // and drifts 0.6 px per frame off it (about with the gel: its step agrees with the neighbours' within
  // keep_step_fraction). Once the track is a third of a spacing off its neighbours' fit, the verification finds nothing
  // at the fit and would keep the track (it moves with the gel); with kept_edge_radius its blob's edge radius, not the
  // marker's, makes it lost.
  synth::Scene s({320, 240}, 6, false);
  const size_t target = 62;
  for (float tol : {0.1f, 0.f}) {
    TrackerOptions o;
    o.kept_edge_radius = tol;
    const auto ref = referenced(s, o);
    Pipeline& p = *ref.pipeline;
    ASSERT_GE(ref.index_of(target), 0);
    const auto k = static_cast<size_t>(ref.index_of(target));
    std::vector<uint8_t> hidden(s.reference.size(), 0);
    hidden[target] = 1;
    int on_dot = 0, kept = 0;
    for (int f = 1; f <= 20; ++f) {
      const cv::Point2f shift(0.8f * static_cast<float>(f), 0.f);
      cv::Mat img = s.render([shift](cv::Point2f) { return shift; }, {}, 1.f, 0.6f, 2.f, 700 + f, hidden);
      const cv::Point2f marker = s.reference[target] + shift;
      draw_spot(img, marker + cv::Point2f(0.f, 0.6f * static_cast<float>(f)), 1.15f * s.radius, 40);
      p.process(img);
      const auto pos = p.tracker().positions()[k];
      const bool far = std::hypot(pos.x - marker.x, pos.y - marker.y) > 5.f;
      on_dot += p.tracker().tracked()[k] && far;
      kept += p.tracker().checks()[k].check == MarkerCheck::Kept;
    }
    std::printf("kept_edge_radius %.2f: tracked on the dot, more than 5 px off the marker, in %d of 20 frames (kept %d)\n",
                tol, on_dot, kept);
    if (tol > 0) {
      EXPECT_EQ(kept, 0);
      EXPECT_EQ(on_dot, 0);
    } else {
      EXPECT_GE(kept, 3);
    }
  }
}

TEST(Tracker, TrustsATrackOffItsFitThatShowsItsMarkersEdge) {
  // A marker pressed 5 px further than its neighbours' fit puts it (a steep field under a tip), with a dark bar of the
  // scene 10 px from its centre: beyond its edge, which stays clean, but inside the correlation's window, which it
  // lowers below trusted_ncc. The consistency check would replace the track by the fit; with trusted_edge_radius the
  // marker's own edge circle keeps it in the field.
  synth::Scene s({640, 480}, 6, false);
  const size_t tip = 97;
  const cv::Point2f at = s.reference[tip];
  const cv::Point2f moved(-4.f, 3.f);
  const auto press = [at, moved](float k) {
    return [at, moved, k](cv::Point2f q) {
      const cv::Point2f d = q - at;
      return std::hypot(d.x, d.y) < 1.f ? k * moved : cv::Point2f(0.f, 0.f);
    };
  };
  for (float tol : {0.03f, 0.f}) {
    TrackerOptions o;
    o.trusted_edge_radius = tol;
    const auto ref = referenced(s, o);
    Pipeline& p = *ref.pipeline;
    ASSERT_GE(ref.index_of(tip), 0);
    const auto k = static_cast<size_t>(ref.index_of(tip));
    MarkerCheck check = MarkerCheck::Filled;
    for (int f = 1; f <= 6; ++f) {
      const float amount = std::min(1.f, static_cast<float>(f) / 4.f);
      cv::Mat img = s.render(press(amount), {}, 1.f, 0.6f, 2.f, 800 + f);
      const cv::Point2f m = at + amount * moved;
      cv::line(img, cv::Point(cvRound(m.x + 10.f), cvRound(m.y - 12.f)), cv::Point(cvRound(m.x + 10.f), cvRound(m.y + 12.f)),
               cv::Scalar(60), 3, cv::LINE_AA);
      p.process(img);
      check = p.tracker().checks()[k].check;
    }
    const auto pos = p.tracker().positions()[k], fpos = p.tracker().field_positions()[k];
    const cv::Point2f truth = at + moved;
    std::printf("trusted_edge_radius %.2f: check %s, track %.2f px from its marker, field position %.2f px\n", tol,
                std::string(check_name(check)).c_str(), std::hypot(pos.x - truth.x, pos.y - truth.y),
                std::hypot(fpos.x - truth.x, fpos.y - truth.y));
    ASSERT_TRUE(p.tracker().tracked()[k]);
    EXPECT_LT(std::hypot(pos.x - truth.x, pos.y - truth.y), 0.3f);
    if (tol > 0) {
      EXPECT_EQ(check, MarkerCheck::Trusted);
      EXPECT_LT(std::hypot(fpos.x - truth.x, fpos.y - truth.y), 0.3f);
    } else {
      EXPECT_EQ(check, MarkerCheck::Replaced);
      EXPECT_GT(std::hypot(fpos.x - truth.x, fpos.y - truth.y), 2.f);
    }
  }
}

TEST(Tracker, KeepsAMarkerTouchedByDarkClutterTracked) {
  // A dark bar sliding past a marker 2 px from its edge: the detector's strict tests reject it. With relaxed_tracking
  // the relaxed tests keep it tracked (in the field with relaxed_in_field, where the consistency check lets it, else
  // left to its neighbours' fit there); without, the track is lost for some frames.
  synth::Scene s({320, 240}, 6, false);
  const size_t target = 62;
  for (int mode : {2, 1, 0}) {  // relaxed and in the field; relaxed, out of the field; not relaxed
    const bool relaxed = mode > 0;
    TrackerOptions o;
    o.relaxed_tracking = relaxed;
    o.relaxed_in_field = mode == 2;
    const auto ref = referenced(s, o);
    Pipeline& p = *ref.pipeline;
    ASSERT_GE(ref.index_of(target), 0);
    const auto i = static_cast<size_t>(ref.index_of(target));
    const cv::Point2f at = s.reference[target];
    int tracked = 0, in_field = 0;
    for (int f = 0; f < 5; ++f) {
      cv::Mat img = s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 500 + f);
      if (f > 0) {  // a dark bar sliding down past the marker's right side, 2 px from its edge
        const float y = at.y - 6.f + 3.f * static_cast<float>(f);
        cv::line(img, cv::Point(cvRound(at.x + s.radius + 2.f), cvRound(y - 8)),
                 cv::Point(cvRound(at.x + s.radius + 2.f), cvRound(y + 8)), cv::Scalar(60), 3, cv::LINE_AA);
      }
      p.process(img);
      if (f == 0) continue;
      tracked += p.tracker().tracked()[i];
      const auto pos = p.tracker().positions()[i], fpos = p.tracker().field_positions()[i];
      in_field += p.tracker().tracked()[i] && pos == fpos;
      EXPECT_LT(std::hypot(pos.x - at.x, pos.y - at.y), 2.f) << "frame " << f;
    }
    std::printf("relaxed_tracking %d, relaxed_in_field %d: tracked in %d of 4 frames, in the field in %d\n", relaxed,
                mode == 2, tracked, in_field);
    if (mode == 2) {  // in the field unless the consistency check replaces it (it did in 1 of the 4 frames)
      EXPECT_EQ(tracked, 4);
      EXPECT_GE(in_field, 3);
    } else if (mode == 1) {
      EXPECT_EQ(tracked, 4);
      EXPECT_LT(in_field, tracked) << "a weak track in the field";
    } else {
      EXPECT_LT(tracked, 4);
    }
  }
}

namespace {
// A pipeline with these detector options, its reference taken on the still scene; then one clean frame and 4 frames
// with `change` applied (rendered with this noise): the frames of those 4 in which scene marker `target` is tracked
// (within 0.75 px of its marker, else a failure).
int tracked_through(const synth::Scene& s, size_t target, const DetectorOptions& detector, uint64_t seed, float noise,
                    const std::function<void(cv::Mat&, cv::Point2f, int)>& change) {
  PipelineOptions po;
  po.detector = detector;
  Pipeline p(po);
  take_reference(p, s);
  const auto match = match_reference(p.tracker(), s);
  const auto it = std::find(match.begin(), match.end(), static_cast<int>(target));
  EXPECT_NE(it, match.end());
  if (it == match.end()) return -1;
  const auto i = static_cast<size_t>(it - match.begin());
  const cv::Point2f at = s.reference[target];
  int tracked = 0;
  for (int f = 0; f < 5; ++f) {
    cv::Mat img = s.render(synth::none(), {}, 1.f, 0.6f, f == 0 ? 2.f : noise, seed + static_cast<uint64_t>(f));
    if (f > 0) change(img, at, f);
    p.process(img);
    if (f == 0) {
      EXPECT_TRUE(p.tracker().tracked()[i]);
      continue;
    }
    if (!p.tracker().tracked()[i]) continue;
    ++tracked;
    const auto pos = p.tracker().positions()[i];
    EXPECT_LT(std::hypot(pos.x - at.x, pos.y - at.y), 0.75f) << "frame " << f;
  }
  return tracked;
}
}  // namespace

TEST(Tracker, KeepsAMarkerHalfCoveredByDarkClutterTracked) {
  // A dark block (grey 20) right against a tracked marker's edge over its whole height: the disc template correlates
  // at about 0.40 there, below even the relaxed tests' 0.48, while the marker's free side still fits its edge circle
  // (17 rays, RMS 0.01 r). With DetectorOptions::edge_ncc the relaxed tests keep it tracked, on its marker; without it
  // it is lost (filled) while the block stands there.
  synth::Scene s({320, 240}, 6, false);
  for (float edge_ncc : {0.3f, 0.f}) {
    DetectorOptions d;
    d.edge_ncc = edge_ncc;
    const int tracked = tracked_through(s, 62, d, 700, 2.f, [&](cv::Mat& img, cv::Point2f at, int) {
      cv::rectangle(img, cv::Rect(cvRound(at.x + s.radius), cvRound(at.y - 3 * s.radius), 5, cvRound(6 * s.radius)),
                    cv::Scalar(20), -1);
    });
    std::printf("edge_ncc %.2f: tracked in %d of 4 frames beside the block\n", edge_ncc, tracked);
    if (edge_ncc > 0) {
      EXPECT_EQ(tracked, 4);
    } else {
      EXPECT_EQ(tracked, 0);
    }
  }
}

TEST(Tracker, KeepsAMarkerOverADarkSceneTracked) {
  // 640x480: the scene around a tracked marker turns dark (its surround x 0.07 + 20 grey levels, noise 1): the marker's
  // contrast falls to about 8 grey levels, under even the relaxed tests' 8.4, while its edge circle stays clean (20
  // rays or so, RMS at most 0.03 r). With DetectorOptions::edge_contrast the relaxed tests keep it tracked; without it it
  // is lost.
  synth::Scene s({640, 480}, 6, false);
  for (float edge_contrast : {0.5f, 0.f}) {
    DetectorOptions d;
    d.edge_contrast = edge_contrast;
    const int tracked = tracked_through(s, 62, d, 900, 0.f, [&](cv::Mat& img, cv::Point2f at, int f) {
      const int h = cvRound(3 * s.radius);
      const cv::Rect roi(cvRound(at.x) - h, cvRound(at.y) - h, 2 * h + 1, 2 * h + 1);
      cv::Mat dark, noise(roi.size(), CV_32F);
      img(roi).convertTo(dark, CV_32F, 0.07, 20.0);
      cv::RNG rng(static_cast<uint64_t>(f));
      rng.fill(noise, cv::RNG::NORMAL, 0, 1.0);
      dark += noise;
      dark.convertTo(img(roi), CV_8U);
    });
    std::printf("edge_contrast %.1f: tracked in %d of 4 frames over the dark scene\n", edge_contrast, tracked);
    if (edge_contrast > 0) {
      EXPECT_EQ(tracked, 4);
    } else {
      EXPECT_EQ(tracked, 0);
    }
  }
}

TEST(Tracker, RepairsAReferenceTakenOnASceneSpot) {
  // A marker hidden while the reference is taken (glare, a dark patch behind it), with a marker-like spot of the scene
  // 3 px beside it (within the lattice test's tolerance): the spot is taken as the marker. Then the spot moves away and
  // the marker shows; the gel stays still. The track goes to the marker, and its displacement departs from its still
  // neighbours' by the reference's error: with repair_frames the reference is moved onto the marker after 3 frames (a
  // clean edge, the same offset each frame, nearer its lattice site) and the field is flat again; without, the 3 px
  // error stays in the field.
  synth::Scene s({640, 480}, 6, false);
  const size_t target = 97;
  const cv::Point2f at = s.reference[target];
  const cv::Point2f spot = at + cv::Point2f(3.f, 0.f);
  for (int frames : {3, 0}) {
    PipelineOptions po;
    po.tracker.repair_frames = frames;
    Pipeline p(po);
    const int k = reference_with_spot(p, s, target, [&](cv::Mat& img) { draw_spot(img, spot, 6.f, 20); });
    ASSERT_GE(k, 0);
    const auto i = static_cast<size_t>(k);
    const cv::Point2f before = p.tracker().reference()[i];
    const float error_before = std::hypot(before.x - at.x, before.y - at.y);
    ASSERT_GT(error_before, 2.f) << "the spot must stand for the marker";
    FrameResult r;
    for (int f = 10; f < 18; ++f) p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 900 + f), r);
    const cv::Point2f after = p.tracker().reference()[i];
    const float error_after = std::hypot(after.x - at.x, after.y - at.y);
    float largest = 0;
    for (size_t g = 0; g < r.field.size(); ++g) largest = std::max(largest, std::hypot(r.field.dx[g], r.field.dy[g]));
    std::printf("repair_frames %d: reference %.2f px off its marker, then %.2f; largest field cell %.2f px\n", frames,
                error_before, error_after, largest);
    ASSERT_TRUE(p.tracker().tracked()[i]);
    if (frames > 0) {
      EXPECT_LT(error_after, 0.3f);
      EXPECT_LT(largest, 0.3f);
    } else {
      EXPECT_EQ(after, before);
      EXPECT_GT(largest, 2.f);
    }
  }
}

TEST(Tracker, AdoptsAMarkerOnceItsLastEstimatesAreSteady) {
  // A marker hidden while the reference was taken, found in its hole with rest estimates 1.2, 0.8, 0.4 px off its site
  // in the first frames (as clutter moving off it pulls them), then on it: the run as a whole is not steady within
  // adopt_fast_px, its last 5 estimates are. With adopt_slide_fraction it is adopted after 8 frames, at the marker;
  // without, it waits for reference_frames (10) estimates.
  synth::Scene s({320, 240}, 6, false);
  const size_t target = 62;
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  hidden[target] = 1;
  const cv::Point2f at = s.reference[target];
  for (float slide : {0.1f, 0.f}) {
    PipelineOptions po;
    po.tracker.adopt_slide_fraction = slide;
    Pipeline p(po);
    for (int f = 0; f < 10; ++f) p.process(s.render(synth::none(), {f, -f}, 1.f, 0.6f, 2.f, 100 + f, hidden));
    ASSERT_TRUE(p.tracker().has_reference());
    ASSERT_EQ(match_reference(p.tracker(), s, 3.f).size(), p.tracker().reference().size());
    const size_t before = p.tracker().reference().size();
    for (int f = 0; f < 8; ++f) {
      const float off = std::max(0.f, 1.2f - 0.4f * static_cast<float>(f));
      const auto motion = [at, off](cv::Point2f q) {
        return std::hypot(q.x - at.x, q.y - at.y) < 1.f ? cv::Point2f(off, 0.f) : cv::Point2f(0.f, 0.f);
      };
      p.process(s.render(motion, {10 + f, -10 - f}, 1.f, 0.6f, 2.f, 200 + f));
    }
    const auto ref = p.tracker().reference();
    std::printf("adopt_slide_fraction %.1f: %zu adopted\n", slide, ref.size() - before);
    if (slide > 0) {
      ASSERT_EQ(ref.size(), before + 1);
      EXPECT_LT(std::hypot(ref.back().x - at.x, ref.back().y - at.y), 0.2f);
    } else {
      EXPECT_EQ(ref.size(), before);
    }
  }
}

TEST(Tracker, ReplacesAnExcusedTrackOnASpotOfAnotherSize) {
  // A twisting patch (a steep field: the neighbours' own fits are 2-3 px off, so their spread excuses a track as far off
  // its fit). Its centre marker is hidden from frame 4 on, and a dark spot of the scene larger than a marker (radius 8
  // against 6) moves with the gel 3 px beside it: the track takes the spot, 4-5 px off its fit. Excused, it stays in
  // the field; with excused_edge_px its blob's edge radius, not its marker's, puts the fit there instead.
  synth::Scene s({640, 480}, 6, false);
  const size_t target = 97;
  const cv::Point2f at = s.reference[target];
  const auto twist = [at](float a) { return synth::contact(at, 30.f, {3.f * a, 0.f}, 0.35f * a); };
  for (float px : {1.f, 0.f}) {
    TrackerOptions o;
    o.excused_edge_px = px;
    const auto ref = referenced(s, o);
    Pipeline& p = *ref.pipeline;
    ASSERT_GE(ref.index_of(target), 0);
    const auto i = static_cast<size_t>(ref.index_of(target));
    std::vector<uint8_t> hidden(s.reference.size(), 0);
    int replaced = 0, in_field = 0;
    for (int f = 1; f <= 10; ++f) {
      const float a = std::min(1.f, static_cast<float>(f) / 6.f);
      const auto motion = twist(a);
      hidden[target] = f >= 4;
      cv::Mat img = s.render(motion, {}, 1.f, 0.6f, 2.f, 1000 + f, hidden);
      const cv::Point2f truth = at + motion(at);
      if (f >= 4) draw_spot(img, truth + cv::Point2f(3.f, 0.f), 8.f, 20);
      p.process(img);
      if (f < 7) continue;
      const auto c = p.tracker().checks()[i];
      const auto pos = p.tracker().positions()[i];
      ASSERT_TRUE(p.tracker().tracked()[i]);
      EXPECT_GT(std::hypot(pos.x - truth.x, pos.y - truth.y), 2.f) << "the track is on the spot, frame " << f;
      EXPECT_LE(c.residual, 3.f * c.spread) << "excused, frame " << f;
      replaced += c.check == MarkerCheck::Replaced;
      in_field += p.tracker().field_positions()[i] == pos;
    }
    std::printf("excused_edge_px %.1f: frames 7-10 replaced %d, in the field %d\n", px, replaced, in_field);
    EXPECT_EQ(replaced, px > 0 ? 4 : 0);
    EXPECT_EQ(in_field, px > 0 ? 0 : 4);
  }
}

TEST(Tracker, TrustsNoTrackOverItsFitWhereASpotStoodForItsMarker) {
  // As in RepairsAReferenceTakenOnASceneSpot, a spot of the scene stands for a hidden marker while the reference is
  // taken, 3 px beside it, but an uneven one (an ellipse: its edge is no clean circle). Then the marker shows and the
  // whole gel moves at once (no rest to repair the reference at): the track, on the marker, clean, is 3 px off its
  // neighbours' fit by its reference's error. Trusted for its correlation it would put that error into the field;
  // since the marker's edge was not clean when it joined the reference, the fit stands in for it. Without the edge
  // radii measured (kept_edge_radius and trusted_edge_radius 0) it is trusted as before.
  synth::Scene s({640, 480}, 6, false);
  const size_t target = 97;
  const cv::Point2f at = s.reference[target];
  const cv::Point2f spot = at + cv::Point2f(3.f, 0.f);
  for (bool radii : {true, false}) {
    PipelineOptions po;
    if (!radii) po.tracker.kept_edge_radius = po.tracker.trusted_edge_radius = 0.f;
    Pipeline p(po);
    const int k = reference_with_spot(p, s, target, [&](cv::Mat& img) {
      cv::ellipse(img, cv::Point(cvRound(spot.x * 16), cvRound(spot.y * 16)), cv::Size(7 * 16, 5 * 16), 0, 0, 360,
                  cv::Scalar(20), -1, cv::LINE_AA, 4);
    });
    ASSERT_GE(k, 0);
    const auto i = static_cast<size_t>(k);
    const cv::Point2f ref = p.tracker().reference()[i];
    ASSERT_GT(std::hypot(ref.x - at.x, ref.y - at.y), 2.f) << "the spot must stand for the marker";
    MarkerCheck check = MarkerCheck::Filled;
    cv::Point2f truth, pos, fpos;
    for (int f = 1; f <= 6; ++f) {
      const cv::Point2f u(1.5f * static_cast<float>(f), 0.f);
      p.process(s.render([u](cv::Point2f) { return u; }, {}, 1.f, 0.6f, 2.f, 950 + f));
      truth = at + u;
      check = p.tracker().checks()[i].check;
      pos = p.tracker().positions()[i];
      fpos = p.tracker().field_positions()[i];
    }
    std::printf("edge radii %d: check %s, track %.2f px from its marker, field displacement %.2f px off\n", radii,
                std::string(check_name(check)).c_str(), std::hypot(pos.x - truth.x, pos.y - truth.y),
                std::hypot((fpos - ref).x - (truth - at).x, (fpos - ref).y - (truth - at).y));
    ASSERT_TRUE(p.tracker().tracked()[i]);
    EXPECT_LT(std::hypot(pos.x - truth.x, pos.y - truth.y), 0.3f);
    if (radii) {
      EXPECT_EQ(check, MarkerCheck::Replaced);
      EXPECT_LT(std::hypot((fpos - ref).x - (truth - at).x, (fpos - ref).y - (truth - at).y), 0.5f);
    } else {
      EXPECT_EQ(check, MarkerCheck::Trusted);
    }
  }
}
