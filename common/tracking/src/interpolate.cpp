#include "tactile/tracking/interpolate.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

struct FieldInterpolator::Weights {
  // cells x valid markers, row-major so each cell's weights are contiguous.
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w;
};

namespace {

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

}  // namespace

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
  // Normalised coordinates (centre of the grid, unit = half-diagonal) keep the system well conditioned.
  const double cx = 0.5 * (grid.bounds.x_min + grid.bounds.x_max);
  const double cy = 0.5 * (grid.bounds.y_min + grid.bounds.y_max);
  const double hx = 0.5 * (grid.bounds.x_max - grid.bounds.x_min);
  const double hy = 0.5 * (grid.bounds.y_max - grid.bounds.y_min);
  const double scale = std::sqrt(hx * hx + hy * hy);
  std::vector<Eigen::Vector2d> sites(n), pts(cells);
  for (int i = 0; i < n; ++i) {
    const auto& p = reference_[index_[i]];
    sites[i] = {(p.x - cx) / scale, (p.y - cy) / scale};
  }
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const auto p = grid.point(r, c);
      pts[r * grid.cols + c] = {(p.x - cx) / scale, (p.y - cy) / scale};
    }
  }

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
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
    const Eigen::MatrixXd x = lu.solve(b);  // (n+3) x cells; A symmetric so W = x^T restricted to sites
    if (x.allFinite()) {
      w = x.topRows(n).transpose();
      ok = (a * x - b).cwiseAbs().maxCoeff() < 1e-6 * (1.0 + b.cwiseAbs().maxCoeff());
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
  const Eigen::Matrix<float, Eigen::Dynamic, 2> f = weights_->w * d;
  for (size_t g = 0; g < out.size(); ++g) {
    out.dx[g] = f(static_cast<Eigen::Index>(g), 0);
    out.dy[g] = f(static_cast<Eigen::Index>(g), 1);
  }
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

}  // namespace tactile::tracking
