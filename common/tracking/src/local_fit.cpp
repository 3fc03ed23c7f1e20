#include "local_fit.hpp"

#include <algorithm>
#include <cmath>

#include "small_solve.hpp"

namespace tactile::tracking::detail {

float median_of(std::vector<float>& v) {
  if (v.empty()) return 0.f;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

bool affine_at(cv::Point2f centre, std::span<const cv::Point2f> pts, std::span<const cv::Point2f> vals,
               cv::Point2f& out) {
  const size_t n = pts.size();
  if (n == 0) return false;
  double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  double su[2] = {0, 0}, sxu[2] = {0, 0}, syu[2] = {0, 0};
  for (size_t k = 0; k < n; ++k) {
    const double x = pts[k].x - centre.x, y = pts[k].y - centre.y;
    const double u[2] = {vals[k].x, vals[k].y};
    s1 += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    for (int c = 0; c < 2; ++c) {
      su[c] += u[c];
      sxu[c] += x * u[c];
      syu[c] += y * u[c];
    }
  }
  const double det = s1 * (sxx * syy - sxy * sxy) - sx * (sx * syy - sxy * sy) + sy * (sx * sxy - sxx * sy);
  // Relative conditioning: det scales with n^3 d^4.
  const double scale = (sxx + syy) / s1;
  double a[2];
  for (int c = 0; c < 2; ++c) {
    if (n < 3 || std::abs(det) < 1e-3 * s1 * s1 * s1 * scale * scale) {
      a[c] = su[c] / s1;
    } else {
      a[c] =
          (su[c] * (sxx * syy - sxy * sxy) - sx * (sxu[c] * syy - sxy * syu[c]) + sy * (sxu[c] * sxy - sxx * syu[c])) /
          det;
    }
  }
  out = {static_cast<float>(a[0]), static_cast<float>(a[1])};
  return true;
}
constexpr double kMaxQuadraticGain = 10.0;
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
bool local_fit_at(cv::Point2f centre, std::span<const cv::Point2f> pts, std::span<const cv::Point2f> vals, float scale,
                  cv::Point2f& out) {
  if (pts.size() < 9) return affine_at(centre, pts, vals, out);
  // Only where the points surround the centre: a quadratic extrapolates wildly (markers at the border).
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const float m = 0.5f * scale;
  if (centre.x < x0 + m || centre.x > x1 - m || centre.y < y0 + m || centre.y > y1 - m)
    return affine_at(centre, pts, vals, out);
  // Normal equations of the quadratic 1, x, y, x^2, xy, y^2 (coordinates over the scale), both components.
  double ata[6][6] = {}, atb[6][2] = {};
  const double inv = 1.0 / std::max(1e-3f, scale);
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = (pts[k].x - centre.x) * inv, y = (pts[k].y - centre.y) * inv;
    const double a[6] = {1, x, y, x * x, x * y, y * y};
    const double u = vals[k].x, v = vals[k].y;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c <= r; ++c) ata[r][c] += a[r] * a[c];
      atb[r][0] += a[r] * u;
      atb[r][1] += a[r] * v;
    }
  }
  for (int r = 0; r < 6; ++r)
    for (int c = r + 1; c < 6; ++c) ata[r][c] = ata[c][r];
  Cholesky<6> chol;
  if (!chol.factor(ata) || chol.rcond_1(ata) < 1e-6) return affine_at(centre, pts, vals, out);
  double cu[6], cv[6];
  for (int r = 0; r < 6; ++r) {
    cu[r] = atb[r][0];
    cv[r] = atb[r][1];
  }
  // Determined by the points only if its value at the centre does not amplify their noise: the variance gain
  // e0' (A'A)^-1 e0 is 0.3..1 for neighbours around a marker of the lattice (up to 3 seen; above 10 the affine fit
  // is used), but hundreds when they lie in two columns or rows with the marker's own one missing (its column of
  // markers untracked beside a thin edge pressed into the gel): x^2 is then fitted to the sub-pixel scatter of the
  // columns, and steps below 1 px became a fit 7 px off at the marker (rcond still 1e-5, above the test above).
  // (A'A)^-1 = L^-T L^-1, so the gain is |L^-1 e0|^2: one forward substitution.
  double z[6] = {1, 0, 0, 0, 0, 0}, gain = 0;
  chol.forward(z);
  for (double v : z) gain += v * v;
  if (gain > kMaxQuadraticGain) return affine_at(centre, pts, vals, out);
  chol.solve(cu);
  chol.solve(cv);
  out = {static_cast<float>(cu[0]), static_cast<float>(cv[0])};
  return true;
}
void gather(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> ref,
            std::span<const cv::Point2f> a, std::span<const cv::Point2f> b, std::vector<cv::Point2f>& pts,
            std::vector<cv::Point2f>& vals) {
  pts.clear();
  vals.clear();
  for (int j : nb) {
    const auto uj = static_cast<size_t>(j);
    if (!ok.empty() && !ok[uj]) continue;
    pts.push_back(ref[uj]);
    vals.push_back(a[uj] - b[uj]);
  }
}
}  // namespace tactile::tracking::detail
