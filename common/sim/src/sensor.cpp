#include "tactile/sim/sensor.hpp"

#include <cmath>
#include <random>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::sim {

GridBounds default_grid(int width, int height) {
  if (width <= 0 || height <= 0) {
    throw InvalidInput("default_grid: image size " + std::to_string(width) + "x" + std::to_string(height) +
                       " is not positive");
  }
  const float sx = static_cast<float>(width) / 640.f;
  const float sy = static_cast<float>(height) / 480.f;
  return GridBounds{46.f * sx, 594.f * sx, 74.f * sy, 406.f * sy};
}

SensorModel SensorModel::fv640() { return SensorModel{}; }

SensorModel SensorModel::fv320() {
  SensorModel s;
  s.name = "fv320";
  s.width = 320;
  s.height = 240;
  s.px_per_mm = 10.0;
  s.marker_radius_px = 3.0;
  return s;
}

SensorModel SensorModel::for_size(int width, int height) {
  if (width == 640 && height == 480) return fv640();
  if (width == 320 && height == 240) return fv320();
  if (width < 160 || height < 120 || width > 4096 || height > 4096) {
    throw InvalidInput("SensorModel::for_size: image size " + std::to_string(width) + "x" + std::to_string(height) +
                       " outside 160x120 .. 4096x4096");
  }
  const double ratio = static_cast<double>(width) / height;
  if (ratio < 1.2 || ratio > 1.45) {
    throw InvalidInput("SensorModel::for_size: image size " + std::to_string(width) + "x" + std::to_string(height) +
                       " is not about 4:3 (the gel window is 32 x 24 mm)");
  }
  SensorModel s;
  s.name = "fv" + std::to_string(width) + "x" + std::to_string(height);
  s.width = width;
  s.height = height;
  s.px_per_mm = 20.0 * width / 640.0;
  s.marker_radius_px = 6.0 * width / 640.0;
  return s;
}

void SensorModel::validate() const {
  auto bad = [&](const std::string& what) { throw InvalidInput("sensor model '" + name + "': " + what); };
  if (width < 64 || height < 48 || width > 8192 || height > 8192)
    bad("image size " + std::to_string(width) + "x" + std::to_string(height) + " outside 64x48 .. 8192x8192");
  if (!(px_per_mm > 0.5 && px_per_mm < 500)) bad("px_per_mm " + std::to_string(px_per_mm) + " outside 0.5..500");
  if (marker_cols < 2 || marker_rows < 2 || marker_cols * marker_rows > 5000)
    bad("marker lattice " + std::to_string(marker_cols) + "x" + std::to_string(marker_rows) + " not in 2x2 .. 5000");
  if (!(marker_pitch_x_mm > 0 && marker_pitch_y_mm > 0))
    bad("marker pitch " + std::to_string(marker_pitch_x_mm) + " x " + std::to_string(marker_pitch_y_mm) +
        " mm is not positive");
  if (!(marker_scatter_mm >= 0 && marker_scatter_mm < 0.25 * std::min(marker_pitch_x_mm, marker_pitch_y_mm)))
    bad("marker_scatter_mm " + std::to_string(marker_scatter_mm) + " must be >= 0 and under a quarter pitch");
  const double min_pitch_px = std::min(marker_pitch_x_mm, marker_pitch_y_mm) * px_per_mm;
  if (!(marker_radius_px >= 1.0 && marker_radius_px < 0.45 * min_pitch_px))
    bad("marker_radius_px " + std::to_string(marker_radius_px) + " must be >= 1 and under 0.45 pitch (" +
        std::to_string(0.45 * min_pitch_px) + " px)");
  const double span_x = (marker_cols - 1) * marker_pitch_x_mm * px_per_mm;
  const double span_y = (marker_rows - 1) * marker_pitch_y_mm * px_per_mm;
  if (span_x >= width || span_y >= height)
    bad("marker lattice (" + std::to_string(span_x) + " x " + std::to_string(span_y) +
        " px) does not fit the image");
}

std::vector<cv::Point2d> SensorModel::marker_reference_mm(uint64_t seed) const {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<cv::Point2d> out;
  out.reserve(static_cast<size_t>(marker_count()));
  for (int r = 0; r < marker_rows; ++r) {
    for (int c = 0; c < marker_cols; ++c) {
      const double x = (c - (marker_cols - 1) * 0.5) * marker_pitch_x_mm + marker_scatter_mm * n(rng);
      const double y = (r - (marker_rows - 1) * 0.5) * marker_pitch_y_mm + marker_scatter_mm * n(rng);
      out.emplace_back(x, y);
    }
  }
  return out;
}

std::vector<cv::Point2d> SensorModel::grid_points_px(int rows, int cols) const {
  if (rows < 2 || cols < 2) {
    throw InvalidInput("grid_points_px: grid " + std::to_string(rows) + "x" + std::to_string(cols) +
                       " must be at least 2x2");
  }
  const GridBounds b = grid();
  std::vector<cv::Point2d> out;
  out.reserve(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      out.emplace_back(b.x_min + (b.x_max - b.x_min) * c / (cols - 1.0),
                       b.y_min + (b.y_max - b.y_min) * r / (rows - 1.0));
    }
  }
  return out;
}

}  // namespace tactile::sim
