#include "tactile/tracking/interpolate.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <cmath>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

struct FieldInterpolator::Weights {
  // cells x valid markers, row-major so each cell's weights are contiguous.
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w;
  // Spline only (empty for the inverse-distance fallback), order (valid sites in index_ order, then the affine
  // part's 3): g the inverse of the spline's system (its sites' block K gives the site weights from the site
  // values, w = K d, for leaving sites out per frame), wf = the cells' rows of B^T g (w is its sites' columns), in
  // double precision for extending by sites (FieldInterpolator::extended).
  Eigen::MatrixXd g, wf;
};

namespace {

// Largest rounding error an extended spline may carry (its affine reproduction in the normalised coordinates, about
// 3e-4 px at 640x480, and its inverse's residual; fresh and single extensions are at 1e-9 or less).
constexpr double kExtendedTolerance = 1e-6;

double tps_kernel(double r2) { return r2 > 1e-300 ? 0.5 * r2 * std::log(r2) : 0.0; }  // r^2 log r

bool finite(const cv::Point2f& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

std::string point_text(const cv::Point2f& p) { return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")"; }

// Shepard weights (inverse squared distance), for fewer than 3 or degenerate sites.
Eigen::MatrixXd idw_weights(const std::vector<Eigen::Vector2d>& sites, const std::vector<Eigen::Vector2d>& cells) {
  Eigen::MatrixXd w(cells.size(), sites.size());
  for (size_t g = 0; g < cells.size(); ++g) {
    double sum = 0;
    for (size_t i = 0; i < sites.size(); ++i) {
      const double d2 = (cells[g] - sites[i]).squaredNorm();
      w(g, i) = 1.0 / (d2 + 1e-9);
      sum += w(g, i);
    }
    w.row(g) /= sum;
  }
  return w;
}

// Normalised coordinates (centre of the grid, unit = half-diagonal) keep the system well conditioned.
Eigen::Vector2d normalised(const GridSpec& grid, cv::Point2f p) {
  const double cx = 0.5 * (grid.bounds.x_min + grid.bounds.x_max);
  const double cy = 0.5 * (grid.bounds.y_min + grid.bounds.y_max);
  const double hx = 0.5 * (grid.bounds.x_max - grid.bounds.x_min);
  const double hy = 0.5 * (grid.bounds.y_max - grid.bounds.y_min);
  const double scale = std::sqrt(hx * hx + hy * hy);
  return {(p.x - cx) / scale, (p.y - cy) / scale};
}

std::vector<Eigen::Vector2d> cell_points(const GridSpec& grid) {
  std::vector<Eigen::Vector2d> pts(static_cast<size_t>(grid.rows * grid.cols));
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) pts[static_cast<size_t>(r * grid.cols + c)] = normalised(grid, grid.point(r, c));
  }
  return pts;
}

}  // namespace

FieldInterpolator FieldInterpolator::extended(std::span<const cv::Point2f> reference) const {
  // Sites appended to a spline: with the old system A (sites, affine part) and its inverse G, the new sites'
  // columns C and block D, the Schur complement S = D - C^T G C gives the new inverse and the cells' weights
  // without solving again: U = G C, V = (E^T - Wf C) S^-1 (E: kernel new sites x cells, Wf = B^T G), then
  // Wf' = [Wf - V U^T, V] and G' = [[G + U S^-1 U^T, -U S^-1], [-S^-1 U^T, S^-1]]. O(m n cells) for m sites.
  const size_t old = reference_.size();
  bool prefix = weights_ && weights_->g.size() > 0 && reference.size() > old;
  for (size_t i = 0; prefix && i < old; ++i) prefix = valid_[i] && reference[i] == reference_[i];
  for (size_t i = old; prefix && i < reference.size(); ++i) prefix = finite(reference[i]);
  if (!prefix) return FieldInterpolator(reference, {}, grid_, options_);
  const auto n = static_cast<Eigen::Index>(index_.size());
  const auto m = static_cast<Eigen::Index>(reference.size() - old);
  const auto cells = static_cast<Eigen::Index>(grid_.rows * grid_.cols);
  std::vector<Eigen::Vector2d> sites(static_cast<size_t>(n)), added(static_cast<size_t>(m));
  for (Eigen::Index i = 0; i < n; ++i) sites[static_cast<size_t>(i)] = normalised(grid_, reference_[static_cast<size_t>(index_[static_cast<size_t>(i)])]);
  for (Eigen::Index a = 0; a < m; ++a) added[static_cast<size_t>(a)] = normalised(grid_, reference[old + static_cast<size_t>(a)]);
  const std::vector<Eigen::Vector2d> pts = cell_points(grid_);
  Eigen::MatrixXd c(n + 3, m), d(m, m), e(m, cells);
  for (Eigen::Index a = 0; a < m; ++a) {
    const auto& q = added[static_cast<size_t>(a)];
    for (Eigen::Index i = 0; i < n; ++i) c(i, a) = tps_kernel((sites[static_cast<size_t>(i)] - q).squaredNorm());
    c(n, a) = 1.0;
    c(n + 1, a) = q.x();
    c(n + 2, a) = q.y();
    for (Eigen::Index b = 0; b < m; ++b)
      d(a, b) = a == b ? options_.smoothing : tps_kernel((added[static_cast<size_t>(b)] - q).squaredNorm());
    for (Eigen::Index g = 0; g < cells; ++g) e(a, g) = tps_kernel((pts[static_cast<size_t>(g)] - q).squaredNorm());
  }
  const Eigen::MatrixXd& g = weights_->g;
  const Eigen::MatrixXd& wf = weights_->wf;
  const Eigen::MatrixXd u = g * c;
  const Eigen::MatrixXd schur = d - c.transpose() * u;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(schur);
  if (!lu.isInvertible()) return FieldInterpolator(reference, {}, grid_, options_);
  const Eigen::MatrixXd si = lu.inverse();
  const Eigen::MatrixXd v = (e.transpose() - wf * c) * si;  // cells x m
  const Eigen::MatrixXd us = u * si;                        // (n+3) x m
  // New order: old sites, added sites, affine part.
  auto weights = std::make_shared<Weights>();
  const Eigen::Index t = n + m + 3;
  weights->wf.resize(cells, t);
  const Eigen::MatrixXd wold = wf - v * u.transpose();
  weights->wf.leftCols(n) = wold.leftCols(n);
  weights->wf.middleCols(n, m) = v;
  weights->wf.rightCols(3) = wold.rightCols(3);
  const Eigen::MatrixXd gold = g + us * u.transpose();  // (n+3) x (n+3), old order
  weights->g.resize(t, t);
  weights->g.topLeftCorner(n, n) = gold.topLeftCorner(n, n);
  weights->g.topRightCorner(n, 3) = gold.topRightCorner(n, 3);
  weights->g.bottomLeftCorner(3, n) = gold.bottomLeftCorner(3, n);
  weights->g.bottomRightCorner(3, 3) = gold.bottomRightCorner(3, 3);
  weights->g.block(0, n, n, m) = -us.topRows(n);
  weights->g.block(n + m, n, 3, m) = -us.bottomRows(3);
  weights->g.block(n, 0, m, n) = -us.topRows(n).transpose();
  weights->g.block(n, n + m, m, 3) = -us.bottomRows(3).transpose();
  weights->g.block(n, n, m, m) = si;
  if (!weights->wf.allFinite() || !weights->g.allFinite()) return FieldInterpolator(reference, {}, grid_, options_);
  // Chained extensions accumulate rounding that a later one can amplify by orders of magnitude (seen: sites beyond
  // the lattice's edge adopted into a 640x480 reference, affine motion 13 px off after 5 extensions while
  // each single extension of a fresh spline stayed at 1e-12; on a synthetic lattice the inverse grew to 1e9 with the
  // cells' weights still right). Checked: the cells' site weights still reproduce affine motion (1, x, y at each
  // cell), and the new sites' and the affine part's rows of the system times the new inverse give the identity's;
  // else built from scratch. O((m + 3) n^2 + 3 n cells): 0.33 -> 0.45 ms per extension at 180 markers, 640x480
  // (a fresh build 16.5 ms); on the acceptance runs 33 of 610 extensions were rebuilt.
  {
    const Eigen::Index ns = n + m;
    Eigen::MatrixXd p(ns, 3), q(cells, 3);
    for (Eigen::Index i = 0; i < ns; ++i) {
      const auto& site = i < n ? sites[static_cast<size_t>(i)] : added[static_cast<size_t>(i - n)];
      p.row(i) << 1.0, site.x(), site.y();
    }
    for (Eigen::Index k = 0; k < cells; ++k)
      q.row(k) << 1.0, pts[static_cast<size_t>(k)].x(), pts[static_cast<size_t>(k)].y();
    const double affine = (weights->wf.leftCols(ns) * p - q).cwiseAbs().maxCoeff();
    Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(m + 3, t);  // the system's rows of the new sites, then P^T
    rows.topLeftCorner(m, n) = c.topRows(n).transpose();
    rows.block(0, n, m, m) = d;
    rows.block(0, ns, m, 3) = c.bottomRows(3).transpose();
    rows.block(m, 0, 3, ns) = p.transpose();
    Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(m + 3, t);
    unit.block(0, n, m, m).setIdentity();
    unit.block(m, ns, 3, 3).setIdentity();
    const double residual = (rows * weights->g - unit).cwiseAbs().maxCoeff();
    if (!(affine <= kExtendedTolerance) || !(residual <= kExtendedTolerance))
      return FieldInterpolator(reference, {}, grid_, options_);
  }
  weights->w = weights->wf.leftCols(n + m).cast<float>();
  FieldInterpolator out;
  out.reference_.assign(reference.begin(), reference.end());
  out.valid_ = valid_;
  out.valid_.resize(reference.size(), 1);
  out.index_ = index_;
  for (size_t i = old; i < reference.size(); ++i) out.index_.push_back(static_cast<int>(i));
  out.grid_ = grid_;
  out.options_ = options_;
  out.weights_ = std::move(weights);
  return out;
}

FieldInterpolator::FieldInterpolator(std::span<const cv::Point2f> reference, std::span<const uint8_t> valid,
                                     const GridSpec& grid, InterpolationOptions options)
    : reference_(reference.begin(), reference.end()), grid_(grid), options_(options) {
  grid.validate();
  if (!valid.empty() && valid.size() != reference.size()) {
    throw InvalidInput("FieldInterpolator: " + std::to_string(valid.size()) + " validity flags for " +
                       std::to_string(reference.size()) + " reference markers");
  }
  if (!std::isfinite(options.smoothing) || options.smoothing < 0) {
    throw InvalidInput("FieldInterpolator: smoothing " + std::to_string(options.smoothing) + " must be >= 0");
  }
  valid_.assign(reference.size(), 1);
  if (!valid.empty()) {
    for (size_t i = 0; i < valid.size(); ++i) valid_[i] = valid[i] ? 1 : 0;
  }
  for (size_t i = 0; i < reference_.size(); ++i) {
    if (!valid_[i]) continue;
    if (!finite(reference_[i])) {
      throw InvalidInput("FieldInterpolator: reference position " + point_text(reference_[i]) + " of marker " +
                         std::to_string(i) + " is not finite");
    }
    index_.push_back(static_cast<int>(i));
  }

  const int n = static_cast<int>(index_.size());
  const int cells = grid.rows * grid.cols;
  auto weights = std::make_shared<Weights>();
  weights->w.setZero(cells, n);
  if (n == 0) {
    weights_ = std::move(weights);
    return;
  }
  std::vector<Eigen::Vector2d> sites(n);
  for (int i = 0; i < n; ++i) sites[i] = normalised(grid, reference_[index_[i]]);
  const std::vector<Eigen::Vector2d> pts = cell_points(grid);

  Eigen::MatrixXd w;
  bool ok = false;
  if (n >= 3) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + 3, n + 3);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) a(i, j) = a(j, i) = tps_kernel((sites[i] - sites[j]).squaredNorm());
      a(i, i) = options.smoothing;
      a(i, n) = a(n, i) = 1.0;
      a(i, n + 1) = a(n + 1, i) = sites[i].x();
      a(i, n + 2) = a(n + 2, i) = sites[i].y();
    }
    Eigen::MatrixXd b(n + 3, cells);
    for (int g = 0; g < cells; ++g) {
      for (int i = 0; i < n; ++i) b(i, g) = tps_kernel((pts[g] - sites[i]).squaredNorm());
      b(n, g) = 1.0;
      b(n + 1, g) = pts[g].x();
      b(n + 2, g) = pts[g].y();
    }
    // Collinear or coincident sites make the system singular: caught by the residual check.
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
    Eigen::MatrixXd g = lu.inverse();
    const Eigen::MatrixXd x = g * b;  // (n+3) x cells; A symmetric so W = x^T restricted to sites
    if (x.allFinite()) {
      w = x.topRows(n).transpose();
      ok = (a * x - b).cwiseAbs().maxCoeff() < 1e-6 * (1.0 + b.cwiseAbs().maxCoeff());
    }
    if (ok) {
      weights->g = std::move(g);
      weights->wf = x.transpose();
    }
  }
  if (!ok) w = idw_weights(sites, pts);
  weights->w = w.cast<float>();
  weights_ = std::move(weights);
}

void FieldInterpolator::apply_displacements(std::span<const cv::Point2f> displacement, Field& out) const {
  if (displacement.size() != reference_.size()) {
    throw InvalidInput("FieldInterpolator::apply: " + std::to_string(displacement.size()) + " marker positions for " +
                       std::to_string(reference_.size()) + " reference markers");
  }
  const int n = static_cast<int>(index_.size());
  Eigen::Matrix<float, Eigen::Dynamic, 2> d(n, 2);
  for (int i = 0; i < n; ++i) {
    const auto& p = displacement[index_[i]];
    if (!finite(p)) {
      throw InvalidInput("FieldInterpolator::apply: displacement " + point_text(p) + " of valid marker " +
                         std::to_string(index_[i]) + " is not finite");
    }
    d(i, 0) = p.x;
    d(i, 1) = p.y;
  }
  if (out.rows != grid_.rows || out.cols != grid_.cols || out.dx.size() != out.size() || out.dy.size() != out.size()) {
    out = Field(grid_.rows, grid_.cols);
  }
  out.bounds = grid_.bounds;
  if (!weights_ || n == 0) {
    std::fill(out.dx.begin(), out.dx.end(), 0.f);
    std::fill(out.dy.begin(), out.dy.end(), 0.f);
    return;
  }
  // Two dot products per cell over its row of weights (a matrix-vector product: the general matrix product
  // would repack the weights every frame).
  const auto& w = weights_->w;
  for (size_t g = 0; g < out.size(); ++g) {
    const auto row = w.row(static_cast<Eigen::Index>(g));
    out.dx[g] = row.dot(d.col(0));
    out.dy[g] = row.dot(d.col(1));
  }
}

void FieldInterpolator::apply_displacements(std::span<const cv::Point2f> displacement, std::span<const uint8_t> known,
                                            Field& out) const {
  if (known.empty()) return apply_displacements(displacement, out);
  if (known.size() != reference_.size() || displacement.size() != reference_.size()) {
    throw InvalidInput("FieldInterpolator::apply: " + std::to_string(displacement.size()) + " displacements and " +
                       std::to_string(known.size()) + " flags for " + std::to_string(reference_.size()) +
                       " reference markers");
  }
  // The spline through the known sites only is the full spline whose weights at the other sites are zero:
  // w = K d, w_M = 0  =>  K_MM d_M = -K_MS d_S (M: valid sites not known, S: known ones). Solved for d_M, the
  // full weights then give exactly the field of a FieldInterpolator built with `known` as validity.
  thread_local std::vector<int> miss;  // positions (weight columns) of the valid sites not known
  miss.clear();
  const int n = static_cast<int>(index_.size());
  int known_count = 0;
  for (int c = 0; c < n; ++c) {
    if (known[static_cast<size_t>(index_[static_cast<size_t>(c)])]) ++known_count;
    else miss.push_back(c);
  }
  if (miss.empty() || !weights_ || weights_->g.size() == 0 || known_count < 3) {
    return apply_displacements(displacement, out);
  }
  const auto m = static_cast<Eigen::Index>(miss.size());
  const Eigen::MatrixXd& k = weights_->g;
  Eigen::MatrixXd kmm(m, m), rhs = Eigen::MatrixXd::Zero(m, 2);
  for (Eigen::Index a = 0; a < m; ++a) {
    const int ra = miss[static_cast<size_t>(a)];
    for (Eigen::Index b = 0; b < m; ++b) kmm(a, b) = k(ra, miss[static_cast<size_t>(b)]);
    for (int c = 0; c < n; ++c) {
      const auto i = static_cast<size_t>(index_[static_cast<size_t>(c)]);
      if (!known[i]) continue;
      const auto& p = displacement[i];
      rhs(a, 0) -= k(ra, c) * p.x;
      rhs(a, 1) -= k(ra, c) * p.y;
    }
  }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(kmm);
  const Eigen::MatrixXd dm = lu.solve(rhs);
  if (!dm.allFinite()) return apply_displacements(displacement, out);
  thread_local std::vector<cv::Point2f> filled;
  filled.assign(displacement.begin(), displacement.end());
  for (Eigen::Index a = 0; a < m; ++a) {
    filled[static_cast<size_t>(index_[static_cast<size_t>(miss[static_cast<size_t>(a)])])] = {
        static_cast<float>(dm(a, 0)), static_cast<float>(dm(a, 1))};
  }
  apply_displacements(filled, out);
}

void FieldInterpolator::apply(std::span<const cv::Point2f> current, std::span<const uint8_t> known, Field& out) const {
  if (current.size() != reference_.size()) {
    throw InvalidInput("FieldInterpolator::apply: " + std::to_string(current.size()) + " marker positions for " +
                       std::to_string(reference_.size()) + " reference markers");
  }
  thread_local std::vector<cv::Point2f> disp;
  disp.assign(current.size(), cv::Point2f(0.f, 0.f));
  for (int i : index_) disp[static_cast<size_t>(i)] = current[static_cast<size_t>(i)] - reference_[static_cast<size_t>(i)];
  apply_displacements(disp, known, out);
}

void FieldInterpolator::apply(std::span<const cv::Point2f> current, Field& out) const {
  if (current.size() != reference_.size()) {
    throw InvalidInput("FieldInterpolator::apply: " + std::to_string(current.size()) + " marker positions for " +
                       std::to_string(reference_.size()) + " reference markers");
  }
  thread_local std::vector<cv::Point2f> disp;
  disp.assign(current.size(), cv::Point2f(0.f, 0.f));
  for (int i : index_) disp[i] = current[i] - reference_[i];
  apply_displacements(disp, out);
}

Field FieldInterpolator::apply(std::span<const cv::Point2f> current) const {
  Field f;
  apply(current, f);
  return f;
}

bool FieldInterpolator::matches(std::span<const cv::Point2f> reference, std::span<const uint8_t> valid,
                                const GridSpec& grid, const InterpolationOptions& options) const {
  if (!weights_ || !(grid == grid_) || !(options == options_) || reference.size() != reference_.size()) return false;
  if (!valid.empty() && valid.size() != valid_.size()) return false;
  for (size_t i = 0; i < reference.size(); ++i) {
    const uint8_t v = valid.empty() ? 1 : (valid[i] ? 1 : 0);
    if (v != valid_[i]) return false;
    if (v && !(reference[i] == reference_[i])) return false;
  }
  return true;
}

Field interpolate_field(std::span<const cv::Point2f> reference, std::span<const cv::Point2f> current,
                        std::span<const uint8_t> valid, const GridSpec& grid, InterpolationOptions options) {
  if (current.size() != reference.size()) {
    throw InvalidInput("interpolate_field: " + std::to_string(current.size()) + " current positions for " +
                       std::to_string(reference.size()) + " reference positions");
  }
  thread_local FieldInterpolator cache;
  if (!cache.matches(reference, valid, grid, options)) cache = FieldInterpolator(reference, valid, grid, options);
  return cache.apply(current);
}

void SupportOptions::validate() const {
  if (!(margin >= 0.f && margin < 100.f)) throw InvalidInput("support options: margin must be in [0, 100) spacings");
  if (!(ramp > 0.f && ramp < 100.f)) throw InvalidInput("support options: ramp must be in (0, 100) spacings");
  if (nearest < 1 || nearest > 64) throw InvalidInput("support options: nearest must be 1..64");
}

void limit_to_support(Field& field, std::span<const cv::Point2f> reference, std::span<const cv::Point2f> current,
                      std::span<const uint8_t> known, float spacing, const SupportOptions& o) {
  FieldSupport(o).apply(field, reference, current, known, spacing);
}

void FieldSupport::apply(Field& field, std::span<const cv::Point2f> reference, std::span<const cv::Point2f> current,
                         std::span<const uint8_t> known, float spacing) {
  const SupportOptions& o = options_;
  if (!o.enabled || !(spacing > 0.f) || field.size() == 0) return;
  if (reference.size() != current.size() || known.size() != reference.size()) {
    throw InvalidInput("limit_to_support: " + std::to_string(reference.size()) + " reference, " +
                       std::to_string(current.size()) + " current and " + std::to_string(known.size()) +
                       " known entries");
  }
  const bool same = valid_ && spacing == spacing_ && field.rows == rows_ && field.cols == cols_ &&
                    field.bounds == bounds_ && std::equal(known.begin(), known.end(), known_.begin(), known_.end()) &&
                    std::equal(reference.begin(), reference.end(), reference_.begin(), reference_.end());
  if (!same) {
    valid_ = true;
    spacing_ = spacing;
    rows_ = field.rows;
    cols_ = field.cols;
    bounds_ = field.bounds;
    known_.assign(known.begin(), known.end());
    reference_.assign(reference.begin(), reference.end());
    cells_.clear();
    std::vector<cv::Point2f> pts;
    std::vector<size_t> ids;
    for (size_t i = 0; i < reference.size(); ++i) {
      if (known[i]) pts.push_back(reference[i]), ids.push_back(i);
    }
    if (pts.size() < 3) return;
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    if (hull.size() < 3) return;
    const GridSpec g = GridSpec::from_bounds(field.bounds, field.rows, field.cols);
    const size_t k = std::min(pts.size(), static_cast<size_t>(o.nearest));
    std::vector<std::pair<float, size_t>> d(pts.size());
    for (int r = 0; r < field.rows; ++r) {
      for (int c = 0; c < field.cols; ++c) {
        const cv::Point2f p = g.point(r, c);
        if (cv::pointPolygonTest(hull, p, false) >= 0) continue;  // inside (the cheap test first)
        const double outside = -cv::pointPolygonTest(hull, p, true);  // px beyond the hull
        const double w = std::clamp((outside / spacing - o.margin) / o.ramp, 0.0, 1.0);
        if (w <= 0.0) continue;
        for (size_t i = 0; i < pts.size(); ++i) d[i] = {std::hypot(pts[i].x - p.x, pts[i].y - p.y), ids[i]};
        std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
        Cell cell{static_cast<size_t>(r) * static_cast<size_t>(field.cols) + static_cast<size_t>(c),
                  static_cast<float>(w), {}};
        for (size_t q = 0; q < k; ++q) cell.nearest.push_back(d[q].second);
        cells_.push_back(std::move(cell));
      }
    }
  }
  for (const Cell& cell : cells_) {
    cv::Point2f mean(0, 0);
    for (size_t i : cell.nearest) mean += current[i] - reference[i];
    mean *= 1.f / static_cast<float>(cell.nearest.size());
    field.dx[cell.index] = (1.f - cell.weight) * field.dx[cell.index] + cell.weight * mean.x;
    field.dy[cell.index] = (1.f - cell.weight) * field.dy[cell.index] + cell.weight * mean.y;
  }
}

}  // namespace tactile::tracking
