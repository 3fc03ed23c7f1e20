#include "tactile/tracking/detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tactile/core/error.hpp"
#include "kernels.hpp"
#include "small_solve.hpp"
#include "template_cache.hpp"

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

namespace {
// Normalised cross-correlation of a dark-disc template with the image: invariant to the background's
// level and contrast, and anchored to the marker's round shape (dark edges and corners of the scene
// correlate only partly), so it does not drift into dark clutter the way a darkness centroid can.
struct DiscTemplate {
  float radius = 0.f;
  float sigma = 0.f;  // unused (the cache key)
  int half = 0;
  int step = 1;
  std::vector<cv::Point> offsets;
  std::vector<float> values;  // zero mean, unit norm
  std::vector<uint8_t> zone;  // 1: core (within 0.6 r), 2: surround (beyond 1.25 r), 0: between
  // The same in fixed point for the correlation: per template row its pixels are contiguous in x.
  struct Row {
    int dy = 0, x0 = 0, len = 0;
    size_t first = 0;
  };
  std::vector<Row> rows;
  std::vector<int16_t> fixed;  // round(values x 2^kFixedBits)
  double fixed_mean = 0, fixed_norm = 1;
  // The rows again as runs of 16 pixels for the SIMD sums (detail::masked_sums16): weights and masks per run
  // (zero past the row's end), and how far the last row's runs read (to keep the reads inside the image).
  std::vector<detail::Run16> runs;
  std::vector<int16_t> run_weights, run_mask;
  int last_dy = 0, last_end = 0;
};
constexpr int kFixedBits = 14;

const DiscTemplate& disc_template(float r) {
  DiscTemplate* slot = nullptr;
  if (detail::lookup(detail::cache_of<DiscTemplate>(), r, 0.f, slot)) return *slot;
  DiscTemplate& t = *slot;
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
      t.zone.push_back(d <= 0.6f * r ? 1 : d >= 1.25f * r ? 2 : 0);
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
  double fs = 0, fss = 0;
  for (size_t k = 0; k < t.values.size(); ++k) {
    const auto q = static_cast<int16_t>(std::lround(t.values[k] * static_cast<float>(1 << kFixedBits)));
    t.fixed.push_back(q);
    fs += q;
    fss += static_cast<double>(q) * q;
    if (t.rows.empty() || t.rows.back().dy != t.offsets[k].y) t.rows.push_back({t.offsets[k].y, t.offsets[k].x, 0, k});
    ++t.rows.back().len;
  }
  for (const auto& row : t.rows) {
    for (int c0 = 0; c0 < row.len; c0 += 16) {
      t.runs.push_back({row.dy, row.x0 + c0});
      for (int l = 0; l < 16; ++l) {
        const bool in = c0 + l < row.len;
        t.run_weights.push_back(in ? t.fixed[row.first + static_cast<size_t>(c0 + l)] : int16_t{0});
        t.run_mask.push_back(in ? int16_t{-1} : int16_t{0});
      }
    }
  }
  t.last_dy = t.rows.back().dy;  // rows run down the image
  for (const auto& run : t.runs) {
    if (run.dy == t.last_dy) t.last_end = std::max(t.last_end, run.dx + 16);
  }
  const double nn = static_cast<double>(t.fixed.size());
  t.fixed_mean = fs / nn;
  t.fixed_norm = std::sqrt(std::max(1e-12, fss - fs * fs / nn));
  return t;
}

float ncc_at(const cv::Mat& g, const DiscTemplate& t, int cx, int cy) {
  // Integer sums (vectorised): sum v, sum v^2, sum T v with the fixed-point template T; the correlation
  // of the zero-mean template is sum T v - mean(T) sum v.
  int32_t si = 0, sii = 0, sti = 0;
  const int16_t* tq = t.fixed.data();
  const detail::Isa isa = detail::best_isa();
  if (isa != detail::Isa::Portable && g.ptr<uint8_t>(cy + t.last_dy) + cx + t.last_end <= g.dataend) {
    detail::masked_sums16(g.ptr<uint8_t>(cy) + cx, static_cast<std::ptrdiff_t>(g.step[0]), t.runs.data(), t.runs.size(),
                          t.run_weights.data(), t.run_mask.data(), si, sii, sti, isa);
  } else {
    for (const auto& row : t.rows) {
    const uint8_t* p = g.ptr<uint8_t>(cy + row.dy) + cx + row.x0;
    const int16_t* q = tq + row.first;
    for (int x = 0; x < row.len; ++x) {
      const int32_t v = p[x];
      si += v;
      sii += v * v;
      sti += static_cast<int32_t>(q[x]) * v;
    }
    }
  }
  const double n = static_cast<double>(t.fixed.size());
  const double var = static_cast<double>(sii) - static_cast<double>(si) * si / n;
  if (var <= 1e-6) return -1.f;
  const double corr = static_cast<double>(sti) - t.fixed_mean * si;
  return static_cast<float>(corr / (t.fixed_norm * std::sqrt(var)));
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

// Sub-pixel fit of a blurred dark disc over a local background (see DetectorOptions::subpixel_fit).
// Model: I(x) = B(x) - A(x) m(x), B = b0 + b1 u + b2 v, A = a0 + a1 u + a2 v (u, v: offsets from the
// window's centre pixel over its half size), m = Phi((r - |x - p|) / s) (a disc of radius r blurred by a
// Gaussian of sigma s, pixel integration included in s). Gauss-Newton in p, r and the six linear
// parameters, two steps; Huber weights (k = 2 x 1.25 x the mean absolute residual of the model before
// the step) take scene clutter inside the window out of the fit.
constexpr float kFitWindow = 1.1f;  // window radius: kFitWindow x r + 2 s (measured best of 0.9..1.4)
constexpr int kFitIterations = 2;
// The fit is kept only within kFitMaxShift radii of the correlation peak (measured 0.15..0.5 on the
// acceptance runs: with 0.35 or 0.5 two tracks of one 640x480 episode slid along with scene clutter moving
// past them; 0.15 cut legitimate corrections), and with a radius within kRmin..kRmax of the nominal one.
constexpr float kFitMaxShift = 0.25f;
constexpr float kRmin = 0.5f, kRmax = 1.6f;
constexpr int kParams = 9;
constexpr size_t kLanes = detail::kColumnPad;  // padding of the pixel loop (a multiple of the SIMD widths)

struct FitWindow {
  float radius = 0.f, sigma = 0.f;
  int half = 0;
  size_t n = 0, padded = 0;  // pixels, and rounded up to kLanes
  std::vector<cv::Point> offsets;
  std::vector<float> x, y, u, v;  // offsets, and offsets / half (padded)
  std::vector<float> mask;        // 1 for a pixel, 0 for padding
  std::vector<uint8_t> outer, inner;
};

const FitWindow& fit_window(float r, float s) {
  FitWindow* slot = nullptr;
  if (detail::lookup(detail::cache_of<FitWindow>(), r, s, slot)) return *slot;
  FitWindow& w = *slot;
  w = FitWindow{};
  w.radius = r;
  w.sigma = s;
  const float R = kFitWindow * r + 2.f * s;
  w.half = static_cast<int>(std::ceil(R));
  for (int y = -w.half; y <= w.half; ++y) {
    for (int x = -w.half; x <= w.half; ++x) {
      const float d = std::hypot(static_cast<float>(x), static_cast<float>(y));
      if (d > R) continue;
      w.offsets.emplace_back(x, y);
      w.x.push_back(static_cast<float>(x));
      w.y.push_back(static_cast<float>(y));
      w.u.push_back(static_cast<float>(x) / static_cast<float>(w.half));
      w.v.push_back(static_cast<float>(y) / static_cast<float>(w.half));
      w.outer.push_back(d >= R - 1.5f);
      w.inner.push_back(d <= 0.5f * r);
    }
  }
  w.n = w.offsets.size();
  w.padded = (w.n + kLanes - 1) / kLanes * kLanes;
  w.mask.assign(w.n, 1.f);
  for (auto* vec : {&w.x, &w.y, &w.u, &w.v, &w.mask}) vec->resize(w.padded, 0.f);
  return w;
}

// Standard normal cdf Phi(z) - 1/2 on |z| <= kZc: an odd polynomial in z / kZc least-squares fitted to
// Phi (max error 3e-5), with its exact derivative as the density (so the Gauss-Newton steps are
// consistent); constant beyond kZc.
constexpr float kZc = 3.2f;
constexpr float kPhiPoly[7] = {1.276472695f,  -2.172826214f, 3.274451627f, -3.684072545f,
                               2.897197945f, -1.394679834f, 0.3028018924f};

using detail::cholesky_solve;

// Entries of the normal equations: the lower triangle of [J r]^T [J r] (J: the Jacobian, r: the
// residuals) row by row, without r^T r.
constexpr int kTri = (kParams + 1) * (kParams + 2) / 2 - 1;

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))  // see kernels.hpp
#endif
bool fit_disc(const cv::Mat& g, cv::Point2f start, float r0, float s, cv::Point2f& out, float& contrast_out) {
  const FitWindow& w = fit_window(r0, s);
  const detail::Isa isa = detail::best_isa();
  const int cx = static_cast<int>(std::lround(start.x)), cy = static_cast<int>(std::lround(start.y));
  if (cx - w.half < 0 || cy - w.half < 0 || cx + w.half >= g.cols || cy + w.half >= g.rows) return false;
  const size_t n = w.n, np = w.padded;
  thread_local std::vector<float> img;
  img.assign(np, 0.f);
  double outer_sum = 0, inner_sum = 0;
  int outer_n = 0, inner_n = 0;
  for (size_t k = 0; k < n; ++k) {
    img[k] = g.at<uint8_t>(cy + w.offsets[k].y, cx + w.offsets[k].x);
    if (w.outer[k]) {
      outer_sum += img[k];
      ++outer_n;
    }
    if (w.inner[k]) {
      inner_sum += img[k];
      ++inner_n;
    }
  }
  if (outer_n == 0 || inner_n == 0) return false;
  // Parameters: ox, oy (centre relative to the window's centre pixel), r, b0 b1 b2, a0 a1 a2.
  float ox = start.x - static_cast<float>(cx), oy = start.y - static_cast<float>(cy), r = r0;
  float b[3] = {static_cast<float>(outer_sum / outer_n), 0.f, 0.f};
  float a[3] = {static_cast<float>(outer_sum / outer_n - inner_sum / inner_n), 0.f, 0.f};
  if (a[0] <= 1.f) return false;
  const float inv_s = 1.f / s;
  const float* wx = w.x.data();
  const float* wy = w.y.data();
  const float* wu = w.u.data();
  const float* wv = w.v.data();
  const float* wm = w.mask.data();
  const float* im = img.data();
#if CV_SIMD128
  thread_local std::vector<float> columns;  // of the weighted Jacobian and the weighted residual
  columns.resize((kParams + 1) * np);
  float* col[kParams + 1];
  for (int q = 0; q <= kParams; ++q) col[q] = columns.data() + static_cast<size_t>(q) * np;
#endif
  float k_huber = 1e30f;
  // Robust scale for the first step already: from the residuals of the starting model (flat background
  // and contrast at the correlation peak), so two steps suffice (measured: as precise at 640x480 as three
  // steps with the scale from the first, slightly less at 320x240, 20 % less time).
  {
    float sum = 0.f;
    size_t k0 = 0;
#if CV_SIMD128
    using namespace cv;
    const v_float32x4 one = v_setall_f32(1.f), vox = v_setall_f32(ox), voy = v_setall_f32(oy),
                      vr = v_setall_f32(r), zscale = v_setall_f32(inv_s / kZc), b0 = v_setall_f32(b[0]),
                      a0 = v_setall_f32(a[0]), half = v_setall_f32(0.5f), tiny = v_setall_f32(1e-8f);
    v_float32x4 vsum = v_setall_f32(0.f);
    for (; k0 + 4 <= np; k0 += 4) {
      const v_float32x4 ex = v_load(wx + k0) - vox, ey = v_load(wy + k0) - voy;
      const v_float32x4 d2 = v_muladd(ex, ex, v_muladd(ey, ey, tiny));
      const v_float32x4 d = d2 * v_invsqrt(d2);
      const v_float32x4 t = v_min(v_max((vr - d) * zscale, v_setall_f32(-1.f)), one);
      const v_float32x4 t2 = t * t;
      v_float32x4 p = v_setall_f32(kPhiPoly[6]);
      for (int q = 5; q >= 0; --q) p = v_muladd(p, t2, v_setall_f32(kPhiPoly[q]));
      const v_float32x4 m = v_muladd(p, t, half);
      vsum = vsum + v_abs((v_load(im + k0) - (b0 - a0 * m)) * v_load(wm + k0));
    }
    sum = v_reduce_sum(vsum);
#endif
    for (size_t k = k0; k < np; ++k) {
      const float ex = wx[k] - ox, ey = wy[k] - oy;
      const float d = std::sqrt(ex * ex + ey * ey);
      float t = (r - d) * inv_s / kZc;
      t = t < -1.f ? -1.f : t > 1.f ? 1.f : t;
      const float t2 = t * t;
      float p = kPhiPoly[6];
      for (int q = 5; q >= 0; --q) p = p * t2 + kPhiPoly[q];
      sum += std::abs(im[k] - (b[0] - a[0] * (0.5f + p * t))) * wm[k];
    }
    k_huber = std::max(2.f, 2.f * 1.25f * sum / static_cast<float>(n));
  }
  for (int it = 0; it < kFitIterations; ++it) {
    // Derivatives in p and r scaled by 1 / a0 (conditioning): the solved steps are a0 x the steps in px.
    const float pscale = 1.f / std::max(a[0], 1.f);
    float tri[kTri];  // lower triangle of [J r]^T [J r], row by row, without r^T r
    float abs_sum = 0.f;
#if CV_SIMD128
    {
      using namespace cv;
      const v_float32x4 one = v_setall_f32(1.f), zero = v_setall_f32(0.f), vox = v_setall_f32(ox),
                        voy = v_setall_f32(oy), vr = v_setall_f32(r), zscale = v_setall_f32(inv_s / kZc),
                        b0 = v_setall_f32(b[0]), b1 = v_setall_f32(b[1]), b2 = v_setall_f32(b[2]),
                        a0 = v_setall_f32(a[0]), a1 = v_setall_f32(a[1]), a2 = v_setall_f32(a[2]),
                        vsk = v_setall_f32(std::sqrt(std::min(k_huber, 1e30f))),
                        dscale = v_setall_f32(inv_s * pscale / kZc), tiny = v_setall_f32(1e-8f),
                        eps = v_setall_f32(1e-6f), half = v_setall_f32(0.5f);
      v_float32x4 cp[7], cdp[7];
      for (int q = 0; q < 7; ++q) {
        cp[q] = v_setall_f32(kPhiPoly[q]);
        cdp[q] = v_setall_f32(static_cast<float>(2 * q + 1) * kPhiPoly[q]);
      }
      v_float32x4 vabs = zero;
      for (size_t k0 = 0; k0 < np; k0 += 4) {
        const v_float32x4 u = v_load(wu + k0), v = v_load(wv + k0), mask = v_load(wm + k0);
        const v_float32x4 ex = v_load(wx + k0) - vox, ey = v_load(wy + k0) - voy;
        const v_float32x4 d2 = v_muladd(ex, ex, v_muladd(ey, ey, tiny));
        const v_float32x4 inv_d = v_invsqrt(d2);
        const v_float32x4 d = d2 * inv_d;
        const v_float32x4 t = v_min(v_max((vr - d) * zscale, zero - one), one);
        const v_float32x4 t2 = t * t;
        v_float32x4 p = cp[6], dp = cdp[6];
        for (int q = 5; q >= 0; --q) {
          p = v_muladd(p, t2, cp[q]);
          dp = v_muladd(dp, t2, cdp[q]);
        }
        const v_float32x4 m = v_muladd(p, t, half);
        const v_float32x4 phi_s = v_select(t2 < one, dp * dscale, zero);  // phi / s x pscale
        const v_float32x4 B = v_muladd(b2, v, v_muladd(b1, u, b0));
        const v_float32x4 A = v_muladd(a2, v, v_muladd(a1, u, a0));
        const v_float32x4 res = (v_load(im + k0) - (B - A * m)) * mask;
        const v_float32x4 ares = v_abs(res);
        vabs = vabs + ares;
        const v_float32x4 sw = mask * v_min(vsk * v_invsqrt(ares + eps), one);  // sqrt(min(1, k / |res|))
        const v_float32x4 ap = A * phi_s * sw;
        const v_float32x4 apd = ap * inv_d;
        const v_float32x4 swm = sw * m;
        v_store(col[0] + k0, zero - apd * ex);  // d model / d ox
        v_store(col[1] + k0, zero - apd * ey);
        v_store(col[2] + k0, zero - ap);  // d model / d r
        v_store(col[3] + k0, sw);
        v_store(col[4] + k0, sw * u);
        v_store(col[5] + k0, sw * v);
        v_store(col[6] + k0, zero - swm);
        v_store(col[7] + k0, zero - swm * u);
        v_store(col[8] + k0, zero - swm * v);
        v_store(col[9] + k0, sw * res);
      }
      abs_sum = v_reduce_sum(vabs);
    }
    detail::normal_products(col, kParams, np, tri, isa);
#else
    for (auto& v : tri) v = 0.f;
    for (size_t k = 0; k < np; ++k) {
      const float u = wu[k], v = wv[k];
      const float ex = wx[k] - ox, ey = wy[k] - oy;
      const float d = std::sqrt(ex * ex + ey * ey + 1e-8f);
      float t = (r - d) * inv_s / kZc;
      t = t < -1.f ? -1.f : t > 1.f ? 1.f : t;
      const float t2 = t * t;
      float p = kPhiPoly[6], dp = 13.f * kPhiPoly[6];
      for (int q = 5; q >= 0; --q) {
        p = p * t2 + kPhiPoly[q];
        dp = dp * t2 + static_cast<float>(2 * q + 1) * kPhiPoly[q];
      }
      const float m = 0.5f + p * t;
      const float phi_s = t2 < 1.f ? dp * inv_s * pscale / kZc : 0.f;
      const float B = b[0] + b[1] * u + b[2] * v;
      const float A = a[0] + a[1] * u + a[2] * v;
      const float res = (im[k] - (B - A * m)) * wm[k];
      const float ares = std::abs(res);
      abs_sum += ares;
      const float sw = wm[k] * std::sqrt(std::min(1.f, k_huber / (ares + 1e-6f)));
      const float ap = A * phi_s * sw;
      const float swm = sw * m;
      const float j[kParams + 1] = {-ap * ex / d, -ap * ey / d, -ap, sw, sw * u, sw * v, -swm, -swm * u, -swm * v,
                                    sw * res};
      int e = 0;
      for (int i = 0; i <= kParams; ++i) {
        for (int q = 0; q <= i && e < kTri; ++q, ++e) tri[e] += j[i] * j[q];
      }
    }
#endif
    k_huber = std::max(2.f, 2.f * 1.25f * abs_sum / static_cast<float>(n));
    double H[kParams][kParams], delta[kParams];
    int e = 0;
    for (int i = 0; i < kParams; ++i) {
      for (int q = 0; q <= i; ++q) H[i][q] = tri[e++];
    }
    for (int q = 0; q < kParams; ++q) delta[q] = tri[e++];
    if (!cholesky_solve(H, delta)) return false;
    ox += std::clamp(static_cast<float>(delta[0]) * pscale, -1.f, 1.f);
    oy += std::clamp(static_cast<float>(delta[1]) * pscale, -1.f, 1.f);
    r += std::clamp(static_cast<float>(delta[2]) * pscale, -0.5f * r0, 0.5f * r0);
    for (int q = 0; q < 3; ++q) {
      b[q] += static_cast<float>(delta[3 + q]);
      a[q] += static_cast<float>(delta[6 + q]);
    }
    if (!(r > kRmin * r0 && r < kRmax * r0) || !(a[0] > 0.f)) return false;
  }
  out = {static_cast<float>(cx) + ox, static_cast<float>(cy) + oy};
  contrast_out = a[0];
  return std::isfinite(out.x) && std::isfinite(out.y);
}

// The same model with the blur s free too, in double precision with the exact normal cdf, over a wider
// window (the blur is unknown): slow, for a sample of markers once per reference. Returns s (effective,
// pixel integration included) or <= 0.
double fit_blur(const cv::Mat& g, cv::Point2f start, float r0, float s0) {
  const double R = 1.2 * r0 + 3.0;
  const int h = static_cast<int>(std::ceil(R));
  const int cx = static_cast<int>(std::lround(start.x)), cy = static_cast<int>(std::lround(start.y));
  if (cx - h < 0 || cy - h < 0 || cx + h >= g.cols || cy + h >= g.rows) return -1;
  constexpr int kP = 10;  // ox oy r s b0 b1 b2 a0 a1 a2
  double th[kP] = {start.x - cx, start.y - cy, r0, s0, 0, 0, 0, 0, 0, 0};
  {
    double ring = 0, core = 0;
    int nr = 0, nc = 0;
    for (int y = -h; y <= h; ++y)
      for (int x = -h; x <= h; ++x) {
        const double d = std::hypot(x, y);
        const double v = g.at<uint8_t>(cy + y, cx + x);
        if (d <= R && d >= R - 1.5) {
          ring += v;
          ++nr;
        } else if (d <= 0.5 * r0) {
          core += v;
          ++nc;
        }
      }
    if (!nr || !nc) return -1;
    th[4] = ring / nr;
    th[7] = ring / nr - core / nc;
    if (th[7] <= 1) return -1;
  }
  double k_huber = 1e30;
  for (int it = 0; it < 8; ++it) {
    double H[kP][kP] = {}, rhs[kP] = {}, abs_sum = 0;
    int n = 0;
    for (int y = -h; y <= h; ++y) {
      for (int x = -h; x <= h; ++x) {
        if (std::hypot(x, y) > R) continue;
        const double u = x / static_cast<double>(h), v = y / static_cast<double>(h);
        const double ex = x - th[0], ey = y - th[1];
        const double d = std::max(1e-6, std::hypot(ex, ey));
        const double z = (th[2] - d) / th[3];
        const double m = 0.5 * std::erfc(-z / std::sqrt(2.0));
        const double phi = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
        const double B = th[4] + th[5] * u + th[6] * v, A = th[7] + th[8] * u + th[9] * v;
        const double res = g.at<uint8_t>(cy + y, cx + x) - (B - A * m);
        abs_sum += std::abs(res);
        ++n;
        const double w = std::abs(res) > k_huber ? k_huber / std::abs(res) : 1.0;
        const double j[kP] = {-A * phi / th[3] * ex / d, -A * phi / th[3] * ey / d, -A * phi / th[3],
                              A * phi * z / th[3],        1, u, v, -m, -m * u, -m * v};
        for (int a = 0; a < kP; ++a) {
          rhs[a] += w * j[a] * res;
          for (int b = 0; b <= a; ++b) H[a][b] += w * j[a] * j[b];
        }
      }
    }
    if (n == 0) return -1;
    k_huber = std::max(2.0, 2.0 * 1.25 * abs_sum / n);
    if (!cholesky_solve(H, rhs)) return -1;
    th[0] += std::clamp(rhs[0], -1.0, 1.0);
    th[1] += std::clamp(rhs[1], -1.0, 1.0);
    th[2] += std::clamp(rhs[2], -0.3 * r0, 0.3 * r0);
    th[3] = std::clamp(th[3] + std::clamp(rhs[3], -0.5 * th[3], 0.5 * th[3]), 0.2, 0.6 * r0 + 1.0);
    for (int q = 4; q < kP; ++q) th[q] += rhs[q];
    if (!(th[2] > 0.5 * r0 && th[2] < 1.6 * r0) || !(th[7] > 0) || std::hypot(th[0], th[1]) > 0.5 * r0) return -1;
  }
  return th[3];
}

// Radial edge fit (see DetectorOptions::radial_edges). Along kRays rays from the start, the radius where the profile
// (bilinear samples every kRayStep px) first rises past the midpoint between the marker's interior on that ray
// (0.3..0.6 r) and the scene just outside it (r + s .. r + s + 0.75 px); a circle rho_k = R + dx cos_k + dy sin_k
// fitted by least squares with weights contrast^2, then again without the rays off by more than 2 x the median
// residual (0.3 px at least); a second round from the moved centre if it moved. Each ray compares the marker with the scene beside it
// on that side only, so a scene that differs around the marker (a checker edge, a dark patch on one side) does not
// pull the centre the way a plane background model does.
constexpr int kRays = 24;
constexpr float kRayStep = 0.5f;  // measured as precise as 0.25 (bin/loc_tracking), half the samples
constexpr int kRayRounds = 2;
// The second round only when the first moved the centre by this much (|dx| + |dy|, px): measured (acceptance runs)
// as precise as always two rounds at 0.02 / 0.05, slightly more precise at 0.1-0.2 (320x240 slip p90 0.129 -> 0.121 px,
// field 0.168 -> 0.167), worse from 0.4; 1.2-1.1 x faster.
constexpr float kRayStop = 0.2f;
constexpr float kRayMaxShift = 0.5f;  // radii from the start, else the start is kept

struct RayTable {
  float radius = 0.f, sigma = 0.f;
  float cs[kRays] = {}, sn[kRays] = {};
  int q_in0 = 0, q_in1 = 0, q_cross = 0, q_out0 = 0, q_end = 0;  // sample index ranges [q_in0, q_in1), ...
  float reach = 0.f;                                             // farthest sample, px
  static constexpr int kMaxSamples = 48;
  // Sample offsets from the centre, sample-major (dx[q][k]: sample q of ray k), four rays per SIMD vector.
  alignas(16) float dx[kMaxSamples][kRays] = {}, dy[kMaxSamples][kRays] = {};
};
static_assert(kRays % 4 == 0, "rays are sampled four at a time");

const RayTable& ray_table(float r, float s) {
  RayTable* slot = nullptr;
  if (detail::lookup(detail::cache_of<RayTable>(), r, s, slot)) return *slot;
  RayTable& t = *slot;
  t = RayTable{};
  t.radius = r;
  t.sigma = s;
  for (int k = 0; k < kRays; ++k) {
    const float th = 2.f * kPi * static_cast<float>(k) / static_cast<float>(kRays);
    t.cs[k] = std::cos(th);
    t.sn[k] = std::sin(th);
  }
  const auto index = [](float dist) { return static_cast<int>(std::ceil(dist / kRayStep - 1e-4f)); };
  t.q_in0 = index(0.3f * r);
  t.q_in1 = static_cast<int>(std::floor(0.6f * r / kRayStep + 1e-4f)) + 1;
  t.q_cross = std::max(1, index(0.6f * r));
  t.q_out0 = index(r + s);
  t.q_end = static_cast<int>(std::floor((r + s + 0.75f) / kRayStep + 1e-4f)) + 1;
  t.reach = static_cast<float>(t.q_end - 1) * kRayStep;
  t.q_end = std::min(t.q_end, RayTable::kMaxSamples);
  for (int k = 0; k < kRays; ++k)
    for (int q = 0; q < t.q_end; ++q) {
      t.dx[q][k] = static_cast<float>(q) * kRayStep * t.cs[k];
      t.dy[q][k] = static_cast<float>(q) * kRayStep * t.sn[k];
    }
  return t;
}

struct EdgeQuality {
  int rays = 0;        // rays of the last round's final fit
  float radius = 0.f;  // the fitted circle's radius R, px
  float rms = 0.f;     // RMS of those rays' crossings about the circle, px
};
bool radial_edge_fit(const cv::Mat& g, cv::Point2f start, float r, float s, float min_contrast, cv::Point2f& out,
                     EdgeQuality& quality) {
  const RayTable& t = ray_table(r, s);
  if (t.q_in1 <= t.q_in0 || t.q_end <= t.q_out0 || t.q_cross <= t.q_in0) return false;
  cv::Point2f c = start;
  float rho[kRays] = {}, w[kRays] = {};
  alignas(16) float prof[RayTable::kMaxSamples][kRays];  // prof[q][k]: sample q of ray k
  bool ok[kRays];
  const size_t stride = g.step[0];
  for (int round = 0; round < kRayRounds; ++round) {
    if (c.x - t.reach - 2.f < 0.f || c.y - t.reach - 2.f < 0.f || c.x + t.reach + 2.f >= static_cast<float>(g.cols) ||
        c.y + t.reach + 2.f >= static_cast<float>(g.rows))
      return false;
    // Bilinear samples of all rays (x, y > 0, checked above: truncation is the floor).
    const uint8_t* data = g.data;
    for (int q = t.q_in0; q < t.q_end; ++q) {
#if CV_SIMD128
      using namespace cv;
      const v_float32x4 cx = v_setall_f32(c.x), cy = v_setall_f32(c.y);
      for (int k0 = 0; k0 < kRays; k0 += 4) {
        const v_float32x4 x = cx + v_load(&t.dx[q][k0]), y = cy + v_load(&t.dy[q][k0]);
        const v_int32x4 ix = v_trunc(x), iy = v_trunc(y);
        const v_float32x4 fx = x - v_cvt_f32(ix), fy = y - v_cvt_f32(iy);
        alignas(16) int xs[4], ys[4];
        v_store(xs, ix);
        v_store(ys, iy);
        alignas(16) float c00[4], c01[4], c10[4], c11[4];
        for (int l = 0; l < 4; ++l) {
          const uint8_t* p0 = data + static_cast<size_t>(ys[l]) * stride + xs[l];
          c00[l] = p0[0];
          c01[l] = p0[1];
          c10[l] = p0[stride];
          c11[l] = p0[stride + 1];
        }
        const v_float32x4 top = v_muladd(fx, v_load(c01) - v_load(c00), v_load(c00));
        const v_float32x4 bottom = v_muladd(fx, v_load(c11) - v_load(c10), v_load(c10));
        v_store(&prof[q][k0], v_muladd(fy, bottom - top, top));
      }
#else
      for (int k = 0; k < kRays; ++k) {
        const float x = c.x + t.dx[q][k], y = c.y + t.dy[q][k];
        const int ix = static_cast<int>(x), iy = static_cast<int>(y);
        const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
        const uint8_t* p0 = data + static_cast<size_t>(iy) * stride + ix;
        const float top = p0[0] + fx * (p0[1] - p0[0]), bottom = p0[stride] + fx * (p0[stride + 1] - p0[stride]);
        prof[q][k] = top + fy * (bottom - top);
      }
#endif
    }
    int valid = 0;
    for (int k = 0; k < kRays; ++k) {
      ok[k] = false;
      float a = 0.f, b = 0.f;
      for (int q = t.q_in0; q < t.q_in1; ++q) a += prof[q][k];
      for (int q = t.q_out0; q < t.q_end; ++q) b += prof[q][k];
      a /= static_cast<float>(t.q_in1 - t.q_in0);
      b /= static_cast<float>(t.q_end - t.q_out0);
      if (b - a < min_contrast) continue;
      const float mid = 0.5f * (a + b);
      for (int q = t.q_cross; q < t.q_end; ++q) {
        if (prof[q][k] >= mid) {
          const float f = (mid - prof[q - 1][k]) / std::max(1e-3f, prof[q][k] - prof[q - 1][k]);
          rho[k] = (static_cast<float>(q - 1) + std::clamp(f, 0.f, 1.f)) * kRayStep;
          w[k] = (b - a) * (b - a);
          ok[k] = true;
          ++valid;
          break;
        }
      }
    }
    if (valid < kRays / 2) return false;
    float x[3] = {};
    for (int pass = 0; pass < 2; ++pass) {
      // Normal equations of rho = R + dx cos + dy sin (weights w), solved by Cramer's rule.
      float s1 = 0, sc = 0, ss = 0, scc = 0, sss = 0, scs = 0, r1 = 0, rc = 0, rs = 0;
      int used = 0;
      for (int k = 0; k < kRays; ++k) {
        const float wk = ok[k] ? w[k] : 0.f, ck = t.cs[k], sk = t.sn[k], wr = wk * (ok[k] ? rho[k] : 0.f);
        s1 += wk;
        sc += wk * ck;
        ss += wk * sk;
        scc += wk * ck * ck;
        sss += wk * sk * sk;
        scs += wk * ck * sk;
        r1 += wr;
        rc += wr * ck;
        rs += wr * sk;
        used += ok[k];
      }
      const float m00 = scc * sss - scs * scs, m01 = sc * sss - scs * ss, m02 = sc * scs - scc * ss;
      const float det = s1 * m00 - sc * m01 + ss * m02;
      if (used < 5 || !(std::abs(det) > 1e-9f * s1 * s1 * s1)) return false;
      const float inv = 1.f / det;
      x[0] = (r1 * m00 - sc * (rc * sss - scs * rs) + ss * (rc * scs - scc * rs)) * inv;
      x[1] = (s1 * (rc * sss - scs * rs) - r1 * m01 + ss * (sc * rs - rc * ss)) * inv;
      x[2] = (s1 * (scc * rs - rc * scs) - sc * (sc * rs - rc * ss) + r1 * m02) * inv;
      if (pass == 1) {
        quality.rays = used;
        quality.radius = x[0];
        float sq = 0.f;
        for (int k = 0; k < kRays; ++k) {
          const float e = ok[k] ? rho[k] - (x[0] + x[1] * t.cs[k] + x[2] * t.sn[k]) : 0.f;
          sq += e * e;
        }
        quality.rms = std::sqrt(sq / static_cast<float>(std::max(1, used)));
        break;
      }
      float res[kRays], sorted[kRays];
      int m = 0;
      for (int k = 0; k < kRays; ++k) {
        res[k] = std::abs(rho[k] - (x[0] + x[1] * t.cs[k] + x[2] * t.sn[k]));
        if (ok[k]) sorted[m++] = res[k];
      }
      std::nth_element(sorted, sorted + m / 2, sorted + m);
      const float limit = std::max(0.3f, 2.f * sorted[m / 2]);
      for (int k = 0; k < kRays; ++k) ok[k] = ok[k] && res[k] <= limit;
    }
    c.x += x[1];
    c.y += x[2];
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || std::hypot(c.x - start.x, c.y - start.y) > kRayMaxShift * r)
      return false;
    if (std::abs(x[1]) + std::abs(x[2]) < kRayStop) break;
  }
  out = c;
  return true;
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
    // Relaxed, a correlation below 0.8 x min_ncc or a contrast below 0.7 x min_contrast needs a clean edge circle
    // (edge_ncc, edge_contrast; tested after the radial edges).
    const bool edge_tests = relaxed && options_.radial_edges;
    bool edge_only = score < (relaxed ? 0.8f : 1.f) * options_.min_ncc;
    if (edge_only && !(edge_tests && options_.edge_ncc > 0 && score >= options_.edge_ncc)) return std::nullopt;
    // Contrast: the disc's core against its surround (the template's outer ring), at the integer peak.
    const int px = static_cast<int>(std::lround(peak.x)), py = static_cast<int>(std::lround(peak.y));
    double core = 0, ring = 0;
    int nc = 0, nr = 0;
    for (size_t k = 0; k < t.offsets.size(); ++k) {
      if (!t.zone[k]) continue;
      const double v = g.at<uint8_t>(py + t.offsets[k].y, px + t.offsets[k].x);
      if (t.zone[k] == 1) {
        core += v;
        ++nc;
      } else {
        ring += v;
        ++nr;
      }
    }
    const float contrast = (nc && nr) ? static_cast<float>(ring / nr - core / nc) : 0.f;
    if (contrast < (relaxed ? 0.7f : 1.f) * options_.min_contrast) {
      if (!(edge_tests && options_.edge_contrast > 0 && contrast >= options_.edge_contrast * options_.min_contrast))
        return std::nullopt;
      edge_only = true;
    }
    Detection d;
    d.position = peak;
    d.contrast = contrast;
    d.radius = r;
    d.score = score;
    const float blur = options_.blur_sigma > 0 ? options_.blur_sigma : 0.15f * r;
    const float s = std::sqrt(blur * blur + 1.f / 12.f);
    bool fitted = false;
    if (options_.subpixel_fit) {
      cv::Point2f p;
      float fa = 0;
      if (fit_disc(g, peak, r, s, p, fa) && std::hypot(p.x - peak.x, p.y - peak.y) <= kFitMaxShift * r &&
          fa >= 0.5f * options_.min_contrast) {
        d.position = p;
        fitted = true;
      }
    }
    if (!fitted && options_.polish) {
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
    if (options_.radial_edges) {
      cv::Point2f q;
      EdgeQuality quality;
      if (radial_edge_fit(g, d.position, r, s, 0.5f * options_.min_contrast, q, quality)) {
        d.position = q;
        d.edge_rays = quality.rays;
        d.edge_radius = quality.radius;
        d.edge_rms = quality.rms;
      }
    }
    if (edge_only && !(d.edge_rays >= options_.edge_ncc_rays && d.edge_rms <= options_.edge_ncc_rms * r))
      return std::nullopt;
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

float MarkerDetector::estimate_blur(const cv::Mat& g, const std::vector<cv::Point2f>& positions, float r) const {
  if (g.empty() || g.type() != CV_8UC1 || positions.empty()) return -1.f;
  const double s0 = std::sqrt(std::pow(0.15 * r, 2) + 1.0 / 12.0);
  const size_t step = std::max<size_t>(1, positions.size() / 60);
  std::vector<double> s;
  for (size_t i = 0; i < positions.size(); i += step) {
    const double v = fit_blur(g, positions[i], r, s0);
    if (v > 0) s.push_back(v);
  }
  if (s.size() < 5) return -1.f;
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
  const double eff = s[s.size() / 2];
  // Effective sigma = sqrt(optical^2 + 1/12) (the pixel's box); small blur: a floor of 0.1 px.
  return static_cast<float>(std::sqrt(std::max(0.01, eff * eff - 1.0 / 12.0)));
}

}  // namespace tactile::tracking
