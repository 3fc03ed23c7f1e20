#pragma once
// A small synthetic FingerVision for the tracking tests and the benchmark: dark anti-aliased markers on a
// lattice over a cluttered, moving, textured scene, with blur, noise and brightness changes. The motion
// model is Lagrangian: the marker whose reference is p is drawn at p + u(p), and the ground-truth field is
// u at the grid points.
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "tactile/core/field.hpp"
#include "tactile/tracking/grid.hpp"

namespace tactile::tracking::synth {

using Motion = std::function<cv::Point2f(cv::Point2f)>;

struct Scene {
  cv::Size size{320, 240};
  float radius = 3.f;
  std::vector<cv::Point2f> reference;
  cv::Mat texture;  // larger than the frame, slid to move the scene
  int margin = 64;

  /// 15 x 12 lattice like the simulated sensor (pitch 2.05 x 1.75 mm at 20 px/mm for 640 px width).
  explicit Scene(cv::Size s, uint64_t seed = 7, bool clutter = true) : size(s) {
    const float k = static_cast<float>(s.width) / 640.f;
    radius = 6.f * k;
    const float px = 41.f * k, py = 35.f * k;
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> scatter(0.f, 0.8f * k);
    for (int r = 0; r < 12; ++r) {
      for (int c = 0; c < 15; ++c) {
        reference.emplace_back(
            (static_cast<float>(s.width) - 1) * 0.5f + (static_cast<float>(c) - 7.f) * px + scatter(rng),
            (static_cast<float>(s.height) - 1) * 0.5f + (static_cast<float>(r) - 5.5f) * py + scatter(rng));
      }
    }
    margin = static_cast<int>(64 * k) + 8;
    const cv::Size ts(s.width + 2 * margin, s.height + 2 * margin);
    cv::Mat base(ts, CV_32F);
    cv::RNG cvrng(static_cast<uint64_t>(seed) * 7919u + 1);
    // Multi-scale smooth noise, mean about 130: strong at the scale of objects, weaker at the scale of the
    // markers (the scene lies behind the gel, out of the camera's focus).
    base.setTo(0);
    for (float scale : {40.f, 12.f, 4.f}) {
      cv::Mat n(ts, CV_32F);
      cvrng.fill(n, cv::RNG::NORMAL, 0, 1);
      cv::GaussianBlur(n, n, {0, 0}, scale * k);
      cv::Scalar mean, sd;
      cv::meanStdDev(n, mean, sd);
      base += n * (1.0 / std::max(sd[0], 1e-6)) * (scale > 30 ? 35.0 : scale > 10 ? 10.0 : 4.0);
    }
    base += 130.0;
    if (clutter) {
      // Dark edges, bars, holes and bright objects: what fools a naive detector.
      for (int i = 0; i < 15; ++i) {
        const cv::Point a(cvrng.uniform(0, ts.width), cvrng.uniform(0, ts.height));
        const cv::Point b(a.x + cvrng.uniform(-80, 80), a.y + cvrng.uniform(-80, 80));
        cv::line(base, a, b, cv::Scalar(cvrng.uniform(5, 50)),
                 std::max(1, static_cast<int>(cvrng.uniform(1, 4) * k * 2)), cv::LINE_AA);
      }
      for (int i = 0; i < 12; ++i) {
        const cv::Point c(cvrng.uniform(0, ts.width), cvrng.uniform(0, ts.height));
        cv::circle(base, c, static_cast<int>(cvrng.uniform(2.f, 10.f) * k * 2), cv::Scalar(cvrng.uniform(0, 40)), -1,
                   cv::LINE_AA);
      }
      for (int i = 0; i < 10; ++i) {
        const cv::Point c(cvrng.uniform(0, ts.width), cvrng.uniform(0, ts.height));
        cv::rectangle(base, cv::Rect(c.x, c.y, cvrng.uniform(10, 60), cvrng.uniform(10, 60)),
                      cv::Scalar(cvrng.uniform(170, 240)), -1);
      }
    }
    cv::GaussianBlur(base, texture, {0, 0}, 0.7);
  }

  /// Renders the markers at ref + motion(ref); hidden[i] != 0 leaves marker i out.
  cv::Mat render(const Motion& motion, cv::Point2i bg_offset = {0, 0}, float brightness = 1.f, float blur = 0.6f,
                 float noise = 2.f, uint64_t seed = 1, const std::vector<uint8_t>& hidden = {}) const {
    const int ox = std::clamp(margin + bg_offset.x, 0, 2 * margin),
              oy = std::clamp(margin + bg_offset.y, 0, 2 * margin);
    cv::Mat img = texture(cv::Rect(ox, oy, size.width, size.height)).clone();
    const float edge = 0.5f;
    const int reach = static_cast<int>(std::ceil(radius + 4));
    for (size_t i = 0; i < reference.size(); ++i) {
      if (i < hidden.size() && hidden[i]) continue;
      const cv::Point2f p = reference[i] + motion(reference[i]);
      const int x0 = std::max(0, static_cast<int>(p.x) - reach),
                x1 = std::min(size.width - 1, static_cast<int>(p.x) + reach);
      const int y0 = std::max(0, static_cast<int>(p.y) - reach),
                y1 = std::min(size.height - 1, static_cast<int>(p.y) + reach);
      for (int y = y0; y <= y1; ++y) {
        float* row = img.ptr<float>(y);
        for (int x = x0; x <= x1; ++x) {
          const float d = std::hypot(static_cast<float>(x) - p.x, static_cast<float>(y) - p.y);
          const float a = 1.f / (1.f + std::exp((d - radius) / edge));
          row[x] = row[x] * (1.f - 0.8f * a) + 8.f * a;
        }
      }
    }
    if (blur > 0) cv::GaussianBlur(img, img, {0, 0}, blur);
    img *= brightness;
    if (noise > 0) {
      cv::Mat n(size, CV_32F);
      cv::RNG r(seed);
      r.fill(n, cv::RNG::NORMAL, 0, noise);
      img += n;
    }
    cv::Mat out;
    img.convertTo(out, CV_8U);
    return out;
  }

  std::vector<cv::Point2f> positions(const Motion& motion) const {
    std::vector<cv::Point2f> p;
    for (const auto& r : reference) p.push_back(r + motion(r));
    return p;
  }

  Field truth(const Motion& motion, const GridSpec& g) const {
    Field f(g.rows, g.cols);
    f.bounds = g.bounds;
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        const cv::Point2f u = motion(g.point(r, c));
        f.x(r, c) = u.x;
        f.y(r, c) = u.y;
      }
    }
    return f;
  }
};

inline Motion none() {
  return [](cv::Point2f) { return cv::Point2f(0, 0); };
}

/// Marker i (the one whose reference lies within 1 px of the point) moved by u[i], any other point by `elsewhere`.
inline Motion per_marker(const Scene& s, std::vector<cv::Point2f> u, cv::Point2f elsewhere = {0, 0}) {
  return [ref = s.reference, u = std::move(u), elsewhere](cv::Point2f q) {
    for (size_t i = 0; i < ref.size(); ++i)
      if (std::hypot(q.x - ref[i].x, q.y - ref[i].y) < 1.f) return u[i];
    return elsewhere;
  };
}

/// Gaussian-windowed shear u, twist theta (rad) and dilation k around centre c with length scale s.
inline Motion contact(cv::Point2f c, float s, cv::Point2f u, float theta = 0.f, float k = 0.f) {
  return [=](cv::Point2f p) {
    const cv::Point2f d = p - c;
    const float g = std::exp(-(d.x * d.x + d.y * d.y) / (2 * s * s));
    const float ct = std::cos(theta) - 1.f, st = std::sin(theta);
    const cv::Point2f rot(ct * d.x - st * d.y, st * d.x + ct * d.y);
    return (u + rot + k * d) * g;
  };
}

inline double rmse(const Field& a, const Field& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    s += (a.dx[i] - b.dx[i]) * (a.dx[i] - b.dx[i]) + (a.dy[i] - b.dy[i]) * (a.dy[i] - b.dy[i]);
  }
  return std::sqrt(s / static_cast<double>(a.size()));  // RMS of the error vector length
}

}  // namespace tactile::tracking::synth
