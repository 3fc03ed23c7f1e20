// Localisation of single markers (detector.hpp) and full-frame detection (detection.hpp) on synthetic frames.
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
#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/lattice.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
float median(std::vector<float> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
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

}  // namespace

TEST(Detector, FindsMarkersWithSubpixelCentres) {
  for (cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)}) {
    for (bool clutter : {false, true}) {
      synth::Scene s(size, 21, clutter);
      const cv::Mat img = s.render(synth::none());
      MarkerDetector det;
      const auto d = find_blobs(img, 0.6f * s.radius, 1.6f * s.radius, det);
      int matched = 0;
      std::vector<float> err;
      for (const auto& r : s.reference) {
        float best = 1e9f;
        for (const auto& x : d) {
          best = std::min(best, std::hypot(x.detection.position.x - r.x, x.detection.position.y - r.y));
        }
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
          auto x = det_o.refine(img, r + cv::Point2f(0.6f, -0.4f), 3.f, s.radius);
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
      // Spurious blobs of the scene are allowed here (the lattice and the reference remove them) but must stay fewer
      // than the markers.
      EXPECT_LT(static_cast<int>(d.size()) - matched, 90) << size;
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
  EXPECT_THROW(find_blobs(cv::Mat(), 2.f, 5.f, det), InvalidInput);
  EXPECT_THROW(find_blobs(cv::Mat(10, 10, CV_32F), 2.f, 5.f, det), InvalidInput);
  EXPECT_THROW(find_blobs(cv::Mat(50, 50, CV_8U, cv::Scalar(100)), 5.f, 2.f, det), InvalidInput);
  EXPECT_THROW(to_grey(cv::Mat(10, 10, CV_32FC3)), InvalidInput);
  // Dark stripes and a dark edge, no markers.
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(150));
  cv::line(img, {10, 30}, {300, 60}, cv::Scalar(20), 3);
  cv::line(img, {40, 200}, {60, 20}, cv::Scalar(10), 2);
  cv::rectangle(img, cv::Rect(200, 100, 120, 140), cv::Scalar(30), -1);
  // A few blobs on the stripes and the box's corners, forming no lattice.
  const auto blobs = find_blobs(img, 2.f, 5.f, det);
  EXPECT_LE(blobs.size(), 6u);
  EXPECT_TRUE(select_on_lattice(blobs, [](cv::Point2f) { return 25.f; }).empty());
  // Refine returns nothing for a flat patch.
  EXPECT_FALSE(det.refine(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), {160, 120}, 5, 3));
}

