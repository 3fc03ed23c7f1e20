#include "tactile/tracking/detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kCoreRadius = 1.2f;  // centroid disk, in marker radii

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

struct Core {
  cv::Point2f centre;
  float peak = 0.f;
  float count = 0.f;
  float elongation = 1.f;
  float ring_dark = 0.f;  // fraction of the annulus as dark as the core
  bool ok = false;
};

// One refinement step around c: plane background from the annulus, half-peak weighted centroid in the core.
Core refine_step(const cv::Mat& g, cv::Point2f c, float r, float level) {
  Core out;
  const float core_r = std::max(kCoreRadius * r, 2.0f);
  const float a0 = std::max(1.7f * r, core_r + 0.5f);
  const float a1 = std::max(2.4f * r, a0 + 1.5f);
  const int x0 = static_cast<int>(std::floor(c.x - a1)), x1 = static_cast<int>(std::ceil(c.x + a1));
  const int y0 = static_cast<int>(std::floor(c.y - a1)), y1 = static_cast<int>(std::ceil(c.y + a1));
  if (x0 < 0 || y0 < 0 || x1 >= g.cols || y1 >= g.rows) return out;
  const float a0s = a0 * a0, a1s = a1 * a1, cs = core_r * core_r;
  // Least-squares plane I = p0 + p1 dx + p2 dy over the annulus, refitted once without the pixels far
  // below the first fit (dark scene clutter or a neighbour touching the annulus).
  double p0 = 0, p1 = 0, p2 = 0;
  float cut = 1e30f;
  for (int pass = 0; pass < 2; ++pass) {
    double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, si = 0, sxi = 0, syi = 0, sii = 0;
    for (int y = y0; y <= y1; ++y) {
      const uint8_t* row = g.ptr<uint8_t>(y);
      const float dy = static_cast<float>(y) - c.y;
      for (int x = x0; x <= x1; ++x) {
        const float dx = static_cast<float>(x) - c.x;
        const float d2 = dx * dx + dy * dy;
        if (d2 < a0s || d2 > a1s) continue;
        const double v = row[x];
        if (pass == 1 && static_cast<float>(p0 + p1 * dx + p2 * dy - v) > cut) continue;
        s1 += 1;
        sx += dx;
        sy += dy;
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
        si += v;
        sxi += dx * v;
        syi += dy * v;
        sii += v * v;
      }
    }
    if (s1 < 6) return out;
    // Solve the 3x3 normal equations by Cramer's rule.
    const double m00 = s1, m01 = sx, m02 = sy, m11 = sxx, m12 = sxy, m22 = syy;
    const double det = m00 * (m11 * m22 - m12 * m12) - m01 * (m01 * m22 - m12 * m02) + m02 * (m01 * m12 - m11 * m02);
    p0 = si / s1;
    p1 = p2 = 0;
    if (std::abs(det) > 1e-9) {
      p0 = (si * (m11 * m22 - m12 * m12) - m01 * (sxi * m22 - m12 * syi) + m02 * (sxi * m12 - m11 * syi)) / det;
      p1 = (m00 * (sxi * m22 - m12 * syi) - si * (m01 * m22 - m12 * m02) + m02 * (m01 * syi - sxi * m02)) / det;
      p2 = (m00 * (m11 * syi - sxi * m12) - m01 * (m01 * syi - sxi * m02) + si * (m01 * m12 - m11 * m02)) / det;
    }
    // Residual spread of the first fit (approximate: plane residuals ~ deviation from the mean).
    const double var = std::max(0.0, sii / s1 - (si / s1) * (si / s1));
    cut = static_cast<float>(std::max(6.0, 2.0 * std::sqrt(var)));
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
  const float t = level * peak;
  // A marker is surrounded by background: a core-dark annulus means an edge, corner or stripe of the scene.
  int ring = 0, ring_dark = 0;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = g.ptr<uint8_t>(y);
    const float dy = static_cast<float>(y) - c.y;
    for (int x = x0; x <= x1; ++x) {
      const float dx = static_cast<float>(x) - c.x;
      const float d2 = dx * dx + dy * dy;
      if (d2 < a0s || d2 > a1s) continue;
      ++ring;
      ring_dark += static_cast<float>(p0 + p1 * dx + p2 * dy) - row[x] > t;
    }
  }
  out.ring_dark = ring > 0 ? static_cast<float>(ring_dark) / static_cast<float>(ring) : 1.f;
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

namespace {
// Normalised cross-correlation of a dark-disc template with the image: invariant to the background's
// level and contrast, and anchored to the marker's round shape (dark edges and corners of the scene
// correlate only partly), so it does not drift into dark clutter the way a darkness centroid can.
struct DiscTemplate {
  float radius = 0.f;
  int half = 0;
  int step = 1;
  std::vector<cv::Point> offsets;
  std::vector<float> values;  // zero mean, unit norm
};

const DiscTemplate& disc_template(float r) {
  thread_local DiscTemplate t;
  if (t.radius == r) return t;
  t = DiscTemplate{};
  t.radius = r;
  t.half = static_cast<int>(std::ceil(1.6f * r));
  t.step = 1;
  double sum = 0;
  for (int y = -t.half; y <= t.half; y += t.step) {
    for (int x = -t.half; x <= t.half; x += t.step) {
      const float d = std::hypot(static_cast<float>(x), static_cast<float>(y));
      if (d > static_cast<float>(t.half)) continue;
      const float v = -1.f / (1.f + std::exp((d - r) / 0.7f));  // dark disc
      t.offsets.emplace_back(x, y);
      t.values.push_back(v);
      sum += v;
    }
  }
  const float mean = static_cast<float>(sum / static_cast<double>(t.values.size()));
  double norm = 0;
  for (auto& v : t.values) {
    v -= mean;
    norm += static_cast<double>(v) * v;
  }
  const float inv = static_cast<float>(1.0 / std::sqrt(std::max(norm, 1e-12)));
  for (auto& v : t.values) v *= inv;
  return t;
}

float ncc_at(const cv::Mat& g, const DiscTemplate& t, int cx, int cy) {
  double si = 0, sii = 0, sti = 0;
  const size_t n = t.values.size();
  for (size_t k = 0; k < n; ++k) {
    const double v = g.at<uint8_t>(cy + t.offsets[k].y, cx + t.offsets[k].x);
    si += v;
    sii += v * v;
    sti += t.values[k] * v;
  }
  const double var = sii - si * si / static_cast<double>(n);
  if (var <= 1e-6) return -1.f;
  return static_cast<float>(sti / std::sqrt(var));
}

// Hill-climbs the NCC surface from start in 3x3 windows; returns the sub-pixel peak and its score.
bool ncc_peak(const cv::Mat& g, const DiscTemplate& t, cv::Point2f start, float max_travel, cv::Point2f& peak,
              float& score) {
  int cx = static_cast<int>(std::lround(start.x)), cy = static_cast<int>(std::lround(start.y));
  constexpr int kW = 1;
  const int margin = t.half + kW + 1;
  float grid[2 * kW + 1][2 * kW + 1];
  for (int iter = 0; iter < 16; ++iter) {
    if (cx - margin < 0 || cy - margin < 0 || cx + margin >= g.cols || cy + margin >= g.rows) return false;
    int bx = 0, by = 0;
    float best = -2.f;
    for (int dy = -kW; dy <= kW; ++dy) {
      for (int dx = -kW; dx <= kW; ++dx) {
        const float v = ncc_at(g, t, cx + dx, cy + dy);
        grid[dy + kW][dx + kW] = v;
        if (v > best) {
          best = v;
          bx = dx;
          by = dy;
        }
      }
    }
    if (std::abs(bx) == kW || std::abs(by) == kW) {  // peak not inside the window: move on
      cx += bx;
      cy += by;
      if (std::hypot(static_cast<float>(cx) - start.x, static_cast<float>(cy) - start.y) > max_travel) return false;
      continue;
    }
    // Gaussian (log-parabola) peak interpolation where the scores are positive, parabola otherwise.
    auto sub = [](float l, float c, float r) {
      if (l > 1e-3f && c > 1e-3f && r > 1e-3f) {
        const float ll = std::log(l), lc = std::log(c), lr = std::log(r);
        const float den = ll - 2.f * lc + lr;
        if (den < -1e-6f) return std::clamp(0.5f * (ll - lr) / den, -0.5f, 0.5f);
      }
      const float den = l - 2.f * c + r;
      return den < -1e-6f ? std::clamp(0.5f * (l - r) / den, -0.5f, 0.5f) : 0.f;
    };
    const float ox = sub(grid[by + kW][bx + kW - 1], best, grid[by + kW][bx + kW + 1]);
    const float oy = sub(grid[by + kW - 1][bx + kW], best, grid[by + kW + 1][bx + kW]);
    peak = {static_cast<float>(cx + bx) + ox, static_cast<float>(cy + by) + oy};
    score = best;
    return true;
  }
  return false;
}
}  // namespace

std::optional<Detection> MarkerDetector::converge(const cv::Mat& g, cv::Point2f start, float r, bool relaxed) const {
  Core core;
  cv::Point2f c = start;
  for (int it = 0; it < 4; ++it) {
    Core next = refine_step(g, c, r, options_.core_level);
    if (!next.ok) return std::nullopt;
    const float move = std::hypot(next.centre.x - c.x, next.centre.y - c.y);
    if (move > r) return std::nullopt;  // not a compact spot here
    core = next;
    c = next.centre;
    if (move < 0.01f) break;
  }
  const float area = core.count;
  const float expected = kPi * r * r;
  const float min_contrast = relaxed ? 0.7f * options_.min_contrast : options_.min_contrast;
  const float max_elongation = relaxed ? 1.6f * options_.max_elongation : options_.max_elongation;
  const float max_ring = relaxed ? std::max(0.6f, options_.max_ring_dark) : options_.max_ring_dark;
  if (core.peak < min_contrast || core.elongation > max_elongation || core.ring_dark > max_ring ||
      area < std::max(2.f, 0.1f * expected) || area > (relaxed ? 3.f : 2.5f) * expected) {
    return std::nullopt;
  }
  Detection d;
  d.position = core.centre;
  d.contrast = core.peak;
  d.radius = std::sqrt(area / kPi);
  return d;
}

std::optional<Detection> MarkerDetector::refine(const cv::Mat& g, cv::Point2f predicted, float search_radius, float r,
                                                bool relaxed) const {
  if (g.type() != CV_8UC1 || g.empty()) return std::nullopt;
  if (!std::isfinite(predicted.x) || !std::isfinite(predicted.y)) return std::nullopt;
  if (options_.min_ncc > 0) {
    const DiscTemplate& t = disc_template(r);
    cv::Point2f peak;
    float score = 0;
    if (!ncc_peak(g, t, predicted, search_radius + 1.f, peak, score)) return std::nullopt;
    if (score < (relaxed ? 0.8f : 1.f) * options_.min_ncc) return std::nullopt;
    // Contrast: the disc's core against its surround (the template's outer ring), at the integer peak.
    const int px = static_cast<int>(std::lround(peak.x)), py = static_cast<int>(std::lround(peak.y));
    double core = 0, ring = 0;
    int nc = 0, nr = 0;
    for (const auto& o : t.offsets) {
      const float d = std::hypot(static_cast<float>(o.x), static_cast<float>(o.y));
      const double v = g.at<uint8_t>(py + o.y, px + o.x);
      if (d <= 0.6f * r) {
        core += v;
        ++nc;
      } else if (d >= 1.25f * r) {
        ring += v;
        ++nr;
      }
    }
    const float contrast = (nc && nr) ? static_cast<float>(ring / nr - core / nc) : 0.f;
    if (contrast < (relaxed ? 0.7f : 1.f) * options_.min_contrast) return std::nullopt;
    Detection d;
    d.position = peak;
    d.contrast = contrast;
    d.radius = r;
    d.score = score;
    if (options_.polish) {
      // Polish with the darkness centroid (more precise on plain surroundings), unless clutter pulls it
      // away from the correlation peak.
      cv::Point2f c = peak;
      bool polished = true;
      for (int it = 0; it < 2 && polished; ++it) {
        const Core k = refine_step(g, c, r, options_.core_level);
        polished = k.ok && std::hypot(k.centre.x - peak.x, k.centre.y - peak.y) <= 0.75f;
        if (polished) c = k.centre;
      }
      if (polished) d.position = c;
    }
    return d;
  }
  // Darkness-centroid mode (min_ncc <= 0):
  // usually the prediction is within a radius of the marker: climb from there to the nearest dark spot.
  if (auto d = converge(g, predicted, r, relaxed)) {
    if (std::hypot(d->position.x - predicted.x, d->position.y - predicted.y) <= search_radius + 0.5f) return d;
  }
  // Otherwise locate the darkest box of about the marker's core size within the search radius.
  const int half_box = std::max(1, static_cast<int>(std::lround(0.5f * r)));
  const int h = static_cast<int>(std::ceil(search_radius));
  const int px = static_cast<int>(std::lround(predicted.x)), py = static_cast<int>(std::lround(predicted.y));
  const int wx0 = px - h - half_box, wx1 = px + h + half_box;
  const int wy0 = py - h - half_box, wy1 = py + h + half_box;
  if (wx0 < 0 || wy0 < 0 || wx1 >= g.cols || wy1 >= g.rows) return std::nullopt;
  // Column sums of box height, then sliding horizontal sums (the window is a few hundred pixels).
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
  auto d = converge(g, cv::Point2f(static_cast<float>(best_p.x), static_cast<float>(best_p.y)), r, relaxed);
  if (d && std::hypot(d->position.x - predicted.x, d->position.y - predicted.y) <= search_radius + r) return d;
  return std::nullopt;
}

std::vector<Detection> MarkerDetector::detect(const cv::Mat& g) const {
  if (g.empty() || g.type() != CV_8UC1) {
    throw InvalidInput("MarkerDetector::detect: image " + size_text(g) + " of type " + std::to_string(g.type()) +
                       " is not a non-empty 8-bit grey image");
  }
  const float r = radius_for(g.cols);
  const int k = 2 * static_cast<int>(std::ceil(1.6f * r)) + 1;
  // Candidates: local maxima of the smoothed black top-hat; refine() then decides by shape and contrast.
  cv::Mat hat, smooth, peaks;
  cv::morphologyEx(g, hat, cv::MORPH_BLACKHAT, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
  const int box = 2 * std::max(1, static_cast<int>(std::lround(0.5f * r))) + 1;
  cv::boxFilter(hat, smooth, CV_32F, {box, box});
  const int nms = 2 * static_cast<int>(std::ceil(r)) + 1;
  cv::dilate(smooth, peaks, cv::getStructuringElement(cv::MORPH_RECT, {nms, nms}));
  const float min_peak = 0.5f * options_.min_contrast;
  std::vector<Detection> out;
  for (int y = 0; y < g.rows; ++y) {
    const float* sr = smooth.ptr<float>(y);
    const float* pr = peaks.ptr<float>(y);
    for (int x = 0; x < g.cols; ++x) {
      if (sr[x] < min_peak || sr[x] < pr[x]) continue;
      auto d = refine(g, cv::Point2f(static_cast<float>(x), static_cast<float>(y)), std::max(1.f, 0.5f * r), r);
      if (d) out.push_back(*d);
    }
  }
  // Two candidates refined onto one spot: keep the darker.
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
