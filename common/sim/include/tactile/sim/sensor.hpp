#pragma once
// The simulated FingerVision sensor: image size, gel size in millimetres, the marker lattice, and the
// default 30x30 field grid every producer of displacement fields uses.
//
// Coordinates: gel millimetres have their origin at the gel centre (= image centre), x right, y down as
// in the image (the convention of tactile_msgs/msg/ContactState). Pixels have their origin at the centre
// of the top-left pixel.
#include <opencv2/core/types.hpp>

#include <string>
#include <vector>

#include "tactile/core/field.hpp"

namespace tactile::sim {

/// Grid bounds of the 30x30 field in an image of the given size: the authors' inset grid
/// (x 46..594, y 74..406 at 640x480), scaled proportionally for other sizes (320x240: x 23..297,
/// y 37..203). Throws InvalidInput for a non-positive size.
GridBounds default_grid(int width, int height);

/// Geometry of one sensor model. Use fv640() or fv320() (or for_size()), then adjust and validate().
struct SensorModel {
  std::string name = "fv640";
  int width = 640;
  int height = 480;
  /// Image scale at the gel surface.
  double px_per_mm = 20.0;
  /// Marker lattice: cols x rows markers centred on the image, pitch in mm.
  int marker_cols = 15;
  int marker_rows = 12;
  double marker_pitch_x_mm = 2.05;
  double marker_pitch_y_mm = 1.75;
  /// Manufacturing scatter of the marker positions (fixed per sensor), mm, standard deviation.
  double marker_scatter_mm = 0.04;
  /// Apparent marker radius in pixels (the real sensor's dots are 4-11 px wide at 320x240).
  double marker_radius_px = 6.0;

  /// The paper's sensor: 640x480, 180 markers, 20 px/mm (gel window 32 x 24 mm).
  static SensorModel fv640();
  /// The same gel seen at 320x240 (10 px/mm).
  static SensorModel fv320();
  /// fv640 or fv320 by image size; other sizes scale fv640 (throws InvalidInput if not 4:3-ish or tiny).
  static SensorModel for_size(int width, int height);

  /// Throws InvalidInput naming the bad field.
  void validate() const;

  double gel_width_mm() const { return width / px_per_mm; }
  double gel_height_mm() const { return height / px_per_mm; }
  int marker_count() const { return marker_cols * marker_rows; }
  GridBounds grid() const { return default_grid(width, height); }

  /// Gel mm -> image px (no lens distortion) and back.
  cv::Point2d mm_to_px(cv::Point2d mm) const {
    return {mm.x * px_per_mm + (width - 1) * 0.5, mm.y * px_per_mm + (height - 1) * 0.5};
  }
  cv::Point2d px_to_mm(cv::Point2d px) const {
    return {(px.x - (width - 1) * 0.5) / px_per_mm, (px.y - (height - 1) * 0.5) / px_per_mm};
  }
  /// Reference (rest) marker positions in gel mm, row-major over the lattice, including the fixed
  /// manufacturing scatter drawn from seed.
  std::vector<cv::Point2d> marker_reference_mm(uint64_t seed = 1) const;
  /// Centres of the field grid cells in px, row-major (rows x cols of the bounds).
  std::vector<cv::Point2d> grid_points_px(int rows = kFieldRows, int cols = kFieldCols) const;
};

}  // namespace tactile::sim
