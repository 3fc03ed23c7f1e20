#include "tactile/tracking/grid.hpp"

#include <cmath>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

GridSpec GridSpec::inset(cv::Size image, int rows, int cols) {
  if (image.width <= 0 || image.height <= 0) {
    throw InvalidInput("GridSpec::inset: image size " + std::to_string(image.width) + "x" +
                       std::to_string(image.height) + " is not positive");
  }
  const float sx = static_cast<float>(image.width) / 640.f;
  const float sy = static_cast<float>(image.height) / 480.f;
  GridSpec g;
  g.rows = rows;
  g.cols = cols;
  g.bounds = GridBounds{46.f * sx, 594.f * sx, 74.f * sy, 406.f * sy};
  g.validate();
  return g;
}

GridSpec GridSpec::from_bounds(GridBounds b, int rows, int cols) {
  GridSpec g;
  g.rows = rows;
  g.cols = cols;
  g.bounds = b;
  g.validate();
  return g;
}

cv::Point2f GridSpec::point(int r, int c) const {
  const float fx = cols > 1 ? static_cast<float>(c) / static_cast<float>(cols - 1) : 0.f;
  const float fy = rows > 1 ? static_cast<float>(r) / static_cast<float>(rows - 1) : 0.f;
  return {bounds.x_min + fx * (bounds.x_max - bounds.x_min), bounds.y_min + fy * (bounds.y_max - bounds.y_min)};
}

void GridSpec::validate() const {
  if (rows < 2 || cols < 2 || rows > 4096 || cols > 4096) {
    throw InvalidInput("GridSpec: grid of " + std::to_string(rows) + "x" + std::to_string(cols) +
                       " cells is invalid (each side must be 2..4096)");
  }
  const auto& b = bounds;
  if (!std::isfinite(b.x_min) || !std::isfinite(b.x_max) || !std::isfinite(b.y_min) || !std::isfinite(b.y_max) ||
      !(b.x_max > b.x_min) || !(b.y_max > b.y_min)) {
    throw InvalidInput("GridSpec: bounds x " + std::to_string(b.x_min) + ".." + std::to_string(b.x_max) + ", y " +
                       std::to_string(b.y_min) + ".." + std::to_string(b.y_max) +
                       " are invalid (need finite values with max > min)");
  }
}

}  // namespace tactile::tracking
