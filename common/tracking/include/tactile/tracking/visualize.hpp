#pragma once
// Pictures of fields and markers: the paper's HSV colouring (hue = direction, saturation = 1,
// value = magnitude) and arrow / marker overlays on camera images.
#include <opencv2/core.hpp>
#include <span>

#include "tactile/core/field.hpp"

namespace tactile::tracking {

struct HsvOptions {
  /// Magnitude (px) shown at full value. <= 0: normalise per field by its largest magnitude, as the
  /// authors' viewer does (a zero field stays black).
  float max_magnitude = 0.f;
  /// Output size; 0x0 = 10 px per cell. Cells are upscaled with bilinear filtering unless nearest is set.
  cv::Size size{};
  bool nearest = false;
};

/// BGR 8UC3 image of the field. Hue: direction of (dx, dy) in image axes (x right, y down), 0 deg = +x =
/// red, then through yellow/green as the angle grows clockwise on screen; value: magnitude. Non-finite
/// entries are drawn black. Throws InvalidInput if the field's vectors do not match rows x cols.
cv::Mat field_to_hsv(const Field& field, const HsvOptions& options = {});

/// Hue (0..360 deg) and value (0..1) used for a vector, exposed so tests and legends agree with the image.
void hsv_of(float dx, float dy, float max_magnitude, float& hue_deg, float& value);

struct ArrowOptions {
  float scale = 3.f;  // arrow length = scale * displacement
  int step = 2;       // draw every step-th cell in each direction
  cv::Scalar color{0, 255, 0};
  int thickness = 1;
};

/// Draws the field's vectors as arrows at the grid points (field.bounds, image pixels) onto a BGR or
/// grey image (grey is converted to BGR in place).
void draw_field_arrows(cv::Mat& image, const Field& field, const ArrowOptions& options = {});

/// Draws markers: tracked ones as green circles, filled (estimated) ones as red, and if reference is
/// given, a line from each reference position to the current one.
void draw_markers(cv::Mat& image, std::span<const cv::Point2f> current, std::span<const uint8_t> tracked = {},
                  std::span<const cv::Point2f> reference = {}, int radius = 3);

}  // namespace tactile::tracking
