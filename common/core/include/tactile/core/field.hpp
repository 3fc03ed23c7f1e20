#pragma once
// A marker displacement field (the paper's D[n] = (dX[n], dY[n])) as a plain value type.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tactile {

/// Where the grid cells sit in the source image, in pixels: cell (0,0) is centred on (x_min, y_min),
/// cell (rows-1, cols-1) on (x_max, y_max).
struct GridBounds {
  float x_min = 0.f;
  float x_max = 0.f;
  float y_min = 0.f;
  float y_max = 0.f;
  bool operator==(const GridBounds&) const = default;
};

/// dX and dY on a rows x cols grid, row-major, in pixels. The paper's grid is 30 x 30.
struct Field {
  int rows = 0;
  int cols = 0;
  std::vector<float> dx;
  std::vector<float> dy;
  GridBounds bounds;

  Field() = default;
  Field(int r, int c) : rows(r), cols(c), dx(static_cast<size_t>(r) * c, 0.f), dy(static_cast<size_t>(r) * c, 0.f) {}
  size_t size() const { return static_cast<size_t>(rows) * static_cast<size_t>(cols); }
  float& x(int r, int c) { return dx[static_cast<size_t>(r) * cols + c]; }
  float& y(int r, int c) { return dy[static_cast<size_t>(r) * cols + c]; }
  float x(int r, int c) const { return dx[static_cast<size_t>(r) * cols + c]; }
  float y(int r, int c) const { return dy[static_cast<size_t>(r) * cols + c]; }
  bool operator==(const Field&) const = default;
};

constexpr int kFieldRows = 30;
constexpr int kFieldCols = 30;

}  // namespace tactile
