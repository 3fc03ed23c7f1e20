#pragma once
// The 30x30 sampling grid of displacement fields and where it sits in the camera image.
#include <opencv2/core/types.hpp>

#include "tactile/core/field.hpp"

namespace tactile::tracking {

/// A rows x cols grid of sample points in image pixels. Cell (r, c) is centred on
///   x = x_min + c * (x_max - x_min) / (cols - 1),  y = y_min + r * (y_max - y_min) / (rows - 1).
struct GridSpec {
  int rows = kFieldRows;
  int cols = kFieldCols;
  GridBounds bounds;

  /// The authors' inset grid: x 46..594, y 74..406 for a 640x480 image, scaled proportionally for other
  /// sizes (320x240: x 23..297, y 37..203). Throws InvalidInput for a non-positive image size.
  static GridSpec inset(cv::Size image, int rows = kFieldRows, int cols = kFieldCols);
  /// A grid spanning the given bounds.
  static GridSpec from_bounds(GridBounds b, int rows = kFieldRows, int cols = kFieldCols);

  /// Position of grid point (r, c) in image pixels.
  cv::Point2f point(int r, int c) const;
  /// Throws InvalidInput (naming the bad value) unless rows, cols >= 2 and the bounds are finite with
  /// x_max > x_min, y_max > y_min.
  void validate() const;
  bool operator==(const GridSpec&) const = default;
};

}  // namespace tactile::tracking
