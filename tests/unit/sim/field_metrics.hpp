#pragma once
// Small field measures for the physics tests: divergence, curl and mean shift near a point.
#include <algorithm>
#include <cmath>

#include "tactile/core/field.hpp"

namespace tactile::sim::test {

struct Local {
  double div = 0, curl = 0, mean_x = 0, mean_y = 0, mean_mag = 0;
  int cells = 0;
};

/// Averages over the interior cells within radius_px of (cx, cy) (image px); radius <= 0: all cells.
inline Local measure(const Field& f, double cx, double cy, double radius_px) {
  Local m;
  const double hx = (f.bounds.x_max - f.bounds.x_min) / (f.cols - 1);
  const double hy = (f.bounds.y_max - f.bounds.y_min) / (f.rows - 1);
  for (int r = 1; r + 1 < f.rows; ++r) {
    for (int c = 1; c + 1 < f.cols; ++c) {
      const double x = f.bounds.x_min + c * hx, y = f.bounds.y_min + r * hy;
      if (radius_px > 0 && std::hypot(x - cx, y - cy) > radius_px) continue;
      m.div += (f.x(r, c + 1) - f.x(r, c - 1)) / (2 * hx) + (f.y(r + 1, c) - f.y(r - 1, c)) / (2 * hy);
      m.curl += (f.y(r, c + 1) - f.y(r, c - 1)) / (2 * hx) - (f.x(r + 1, c) - f.x(r - 1, c)) / (2 * hy);
      m.mean_x += f.x(r, c);
      m.mean_y += f.y(r, c);
      m.mean_mag += std::hypot(f.x(r, c), f.y(r, c));
      ++m.cells;
    }
  }
  if (m.cells > 0) {
    m.div /= m.cells;
    m.curl /= m.cells;
    m.mean_x /= m.cells;
    m.mean_y /= m.cells;
    m.mean_mag /= m.cells;
  }
  return m;
}

/// The largest radius (px, at most want) of a disc around (cx, cy) that stays inside the grid.
inline double inside_radius(const Field& f, double cx, double cy, double want) {
  const double r = std::min({cx - f.bounds.x_min, f.bounds.x_max - cx, cy - f.bounds.y_min, f.bounds.y_max - cy});
  return std::max(1.0, std::min(want, r));
}

inline double mean_magnitude(const Field& f) {
  double s = 0;
  for (size_t i = 0; i < f.size(); ++i) s += std::hypot(f.dx[i], f.dy[i]);
  return s / static_cast<double>(f.size());
}

}  // namespace tactile::sim::test
