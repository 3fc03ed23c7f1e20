#include "tactile/tracking/detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <opencv2/imgproc.hpp>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

struct Core {
  cv::Point2f centre;
  float peak = 0.f;
  float count = 0.f;
  float elongation = 1.f;
  bool ok = false;
};

// One refinement step around c: plane background from the annulus, half-peak weighted centroid in the core.
Core refine_step(const cv::Mat& g, cv::Point2f c, float r) {
  Core out;
  const float core_r = std::max(1.5f * r, 2.0f);
  const float a0 = std::max(1.8f * r, core_r + 0.5f);
  const float a1 = std::max(2.6f * r, a0 + 1.5f);
  const int x0 = static_cast<int>(std::floor(c.x - a1)), x1 = static_cast<int>(std::ceil(c.x + a1));
  const int y0 = static_cast<int>(std::floor(c.y - a1)), y1 = static_cast<int>(std::ceil(c.y + a1));
  if (x0 < 0 || y0 < 0 || x1 >= g.cols || y1 >= g.rows) return out;
  const float a0s = a0 * a0, a1s = a1 * a1, cs = core_r * core_r;
  // Least-squares plane I = p0 + p1 dx + p2 dy over the annulus.
  double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, si = 0, sxi = 0, syi = 0;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = g.ptr<uint8_t>(y);
    const float dy = static_cast<float>(y) - c.y;
    for (int x = x0; x <= x1; ++x) {
      const float dx = static_cast<float>(x) - c.x;
      const float d2 = dx * dx + dy * dy;
      if (d2 < a0s || d2 > a1s) continue;
      const double v = row[x];
      s1 += 1;
      sx += dx;
      sy += dy;
      sxx += dx * dx;
      sxy += dx * dy;
      syy += dy * dy;
      si += v;
      sxi += dx * v;
      syi += dy * v;
    }
  }
  if (s1 < 6) return out;
  // Solve the 3x3 normal equations by Cramer's rule.
  const double m00 = s1, m01 = sx, m02 = sy, m11 = sxx, m12 = sxy, m22 = syy;
  const double det = m00 * (m11 * m22 - m12 * m12) - m01 * (m01 * m22 - m12 * m02) + m02 * (m01 * m12 - m11 * m02);
  double p0 = si / s1, p1 = 0, p2 = 0;
  if (std::abs(det) > 1e-9) {
    p0 = (si * (m11 * m22 - m12 * m12) - m01 * (sxi * m22 - m12 * syi) + m02 * (sxi * m12 - m11 * syi)) / det;
    p1 = (m00 * (sxi * m22 - m12 * syi) - si * (m01 * m22 - m12 * m02) + m02 * (m01 * syi - sxi * m02)) / det;
    p2 = (m00 * (m11 * syi - sxi * m12) - m01 * (m01 * syi - sxi * m02) + si * (m01 * m12 - m11 * m02)) / det;
  }
  const int cx0 = static_cast<int>(std::floor(c.x - core_r)), cx1 = static_cast<int>(std::ceil(c.x + core_r));
  const int cy0 = static_cast<int>(std::floor(c.y - core_r)), cy1 = static_cast<int>(std::ceil(c.y + core_r));
  float peak = 0.f;
  for (int y = cy0; y <= cy1; ++y) {
    const uint8_t* row = g.ptr<uint8_t>(y);
    const float dy = static_cast<float>(y) - c.y;
    for (int x = cx0; x <= cx1; ++x) {
      const float dx = static_cast<float>(x) - c.x;
      if (dx * dx + dy * dy > cs) continue;
      const float dark = static_cast<float>(p0 + p1 * dx + p2 * dy) - row[x];
      peak = std::max(peak, dark);
    }
  }
  if (peak <= 0.f) return out;
  const float t = 0.5f * peak;
  double w = 0, wx = 0, wy = 0, wxx = 0, wxy = 0, wyy = 0;
  int count = 0;
  for (int y = cy0; y <= cy1; ++y) {
    const uint8_t* row = g.ptr<uint8_t>(y);
    const float dy = static_cast<float>(y) - c.y;
    for (int x = cx0; x <= cx1; ++x) {
      const float dx = static_cast<float>(x) - c.x;
      if (dx * dx + dy * dy > cs) continue;
      const float dark = static_cast<float>(p0 + p1 * dx + p2 * dy) - row[x] - t;
      if (dark <= 0.f) continue;
      ++count;
      w += dark;
      wx += dark * dx;
      wy += dark * dy;
      wxx += dark * dx * dx;
      wxy += dark * dx * dy;
      wyy += dark * dy * dy;
    }
  }
  if (w <= 0) return out;
  const double mx = wx / w, my = wy / w;
  const double cxx = wxx / w - mx * mx, cxy = wxy / w - mx * my, cyy = wyy / w - my * my;
  const double tr = cxx + cyy, dt = cxx * cyy - cxy * cxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - dt));
  const double l1 = tr / 2 + disc, l2 = std::max(tr / 2 - disc, 1e-3);
  out.centre = {c.x + static_cast<float>(mx), c.y + static_cast<float>(my)};
  out.peak = peak;
  out.count = static_cast<float>(count);
  out.elongation = static_cast<float>(std::sqrt(l1 / l2));
  out.ok = true;
  return out;
}
}  // namespace

cv::Mat to_grey(const cv::Mat& image) {
  if (image.empty()) throw InvalidInput("to_grey: empty image");
  if (image.dims != 2) throw InvalidInput("to_grey: image has " + std::to_string(image.dims) + " dimensions, not 2");
  switch (image.type()) {
    case CV_8UC1:
      return image;
    case CV_8UC3: {
      cv::Mat g;
      cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
      return g;
    }
    case CV_8UC4: {
      cv::Mat g;
      cv::cvtColor(image, g, cv::COLOR_BGRA2GRAY);
      return g;
    }
    case CV_16UC1: {
      cv::Mat g;
      image.convertTo(g, CV_8U, 1.0 / 256.0);
      return g;
    }
    default:
      throw InvalidInput("to_grey: image " + size_text(image) + " of OpenCV type " + std::to_string(image.type()) +
                         " is not 8-bit grey, BGR, BGRA or 16-bit grey");
  }
}

float MarkerDetector::radius_for(int image_width) const {
  if (options_.marker_radius > 0) return options_.marker_radius;
  return std::max(1.5f, 6.f * static_cast<float>(image_width) / 640.f);
}

std::optional<Detection> MarkerDetector::refine(const cv::Mat& g, cv::Point2f predicted, float search_radius,
                                                float r) const {
  if (g.type() != CV_8UC1 || g.empty()) return std::nullopt;
  if (!std::isfinite(predicted.x) || !std::isfinite(predicted.y)) return std::nullopt;
  // Locate: darkest box of about the marker's core size within the search radius.
  const int half_box = std::max(1, static_cast<int>(std::lround(0.5f * r)));
  const int h = static_cast<int>(std::ceil(search_radius));
  const int px = static_cast<int>(std::lround(predicted.x)), py = static_cast<int>(std::lround(predicted.y));
  const int wx0 = px - h - half_box, wx1 = px + h + half_box;
  const int wy0 = py - h - half_box, wy1 = py + h + half_box;
  if (wx0 < 0 || wy0 < 0 || wx1 >= g.cols || wy1 >= g.rows) return std::nullopt;
  // Column sums of box height, then sliding horizontal sums (window is small: a few hundred pixels).
  const int ww = wx1 - wx0 + 1;
  const int box = 2 * half_box + 1;
  thread_local std::vector<int> colsum;
  colsum.assign(static_cast<size_t>(ww), 0);
  const float s2 = search_radius * search_radius;
  int best = INT32_MAX;
  cv::Point best_p(px, py);
  for (int cy = py - h; cy <= py + h; ++cy) {
    std::fill(colsum.begin(), colsum.end(), 0);
    for (int y = cy - half_box; y <= cy + half_box; ++y) {
      const uint8_t* row = g.ptr<uint8_t>(y) + wx0;
      for (int i = 0; i < ww; ++i) colsum[static_cast<size_t>(i)] += row[i];
    }
    int acc = 0;
    for (int i = 0; i < box; ++i) acc += colsum[static_cast<size_t>(i)];
    for (int cx = px - h; cx <= px + h; ++cx) {
      const int i0 = cx - half_box - wx0;
      if (cx > px - h) acc += colsum[static_cast<size_t>(i0 + box - 1)] - colsum[static_cast<size_t>(i0 - 1)];
      const float dx = static_cast<float>(cx) - predicted.x, dy = static_cast<float>(cy) - predicted.y;
      if (dx * dx + dy * dy > s2 + 0.5f) continue;
      if (acc < best) {
        best = acc;
        best_p = {cx, cy};
      }
    }
  }
  Core core;
  cv::Point2f c(static_cast<float>(best_p.x), static_cast<float>(best_p.y));
  for (int it = 0; it < 3; ++it) {
    Core next = refine_step(g, c, r);
    if (!next.ok) return std::nullopt;
    const float move = std::hypot(next.centre.x - c.x, next.centre.y - c.y);
    if (move > r) return std::nullopt;  // not a compact spot here
    core = next;
    c = next.centre;
    if (move < 0.01f) break;
  }
  const float area = core.count;
  const float expected = kPi * r * r;
  if (core.peak < options_.min_contrast || core.elongation > options_.max_elongation ||
      area < std::max(2.f, 0.1f * expected) || area > 2.5f * expected) {
    return std::nullopt;
  }
  Detection d;
  d.position = core.centre;
  d.contrast = core.peak;
  d.radius = std::sqrt(area / kPi);
  return d;
}

std::vector<Detection> MarkerDetector::detect(const cv::Mat& g) const {
  if (g.empty() || g.type() != CV_8UC1) {
    throw InvalidInput("MarkerDetector::detect: image " + size_text(g) + " of type " + std::to_string(g.type()) +
                       " is not a non-empty 8-bit grey image");
  }
  const float r = radius_for(g.cols);
  const int k = 2 * static_cast<int>(std::ceil(1.6f * r)) + 1;
  cv::Mat hat, bin, labels, stats, centroids;
  cv::morphologyEx(g, hat, cv::MORPH_BLACKHAT, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
  cv::threshold(hat, bin, 0.6 * options_.min_contrast, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8, CV_32S);
  const float expected = kPi * r * r;
  std::vector<Detection> out;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    const int bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    if (area < options_.min_area_ratio * expected || area > options_.max_area_ratio * expected) continue;
    if (static_cast<float>(area) < options_.min_fill * static_cast<float>(bw * bh)) continue;
    if (std::max(bw, bh) > 2.5f * std::min(bw, bh) + 1) continue;
    const cv::Point2f c(static_cast<float>(centroids.at<double>(i, 0)), static_cast<float>(centroids.at<double>(i, 1)));
    auto d = refine(g, c, std::max(1.f, 0.5f * r), r);
    if (d) out.push_back(*d);
  }
  // Two components refined onto one spot: keep the darker.
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) { return a.contrast > b.contrast; });
  std::vector<Detection> unique;
  for (const auto& d : out) {
    bool dup = false;
    for (const auto& u : unique) {
      if (std::hypot(u.position.x - d.position.x, u.position.y - d.position.y) < r) {
        dup = true;
        break;
      }
    }
    if (!dup) unique.push_back(d);
  }
  return unique;
}

}  // namespace tactile::tracking
