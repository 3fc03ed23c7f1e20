#pragma once
// Detection of the gel's dark markers with sub-pixel centres.
//
// Full-frame detection (used to take the reference and to re-acquire after a jump): black top-hat
// (grey closing minus image) at the marker scale, threshold, connected components filtered by area,
// fill ratio and elongation, then each blob refined like a tracked marker. Dark edges and stripes of the
// scene behind the clear gel fail the shape tests; dark spots of the scene that pass them are removed
// later by the reference's steadiness and lattice-spacing tests (see tracker.hpp).
//
// Local refinement (used per marker and per frame, in a small window only): locate the darkest
// marker-sized spot within the search radius of the prediction, fit a plane to the surrounding annulus
// as the local background (handles the textured, moving scene and lighting gradients), and take the
// darkness-weighted centroid of the pixels darker than half the peak darkness; two iterations.
// The half-peak threshold keeps the weights symmetric under blur and brightness changes.
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace tactile::tracking {

struct DetectorOptions {
  /// Apparent marker radius in pixels; <= 0: 6 px scaled by image width / 640 (the simulated sensor's
  /// markers; the real 320x240 FingerVision's are about 4 px).
  float marker_radius = 0.f;
  /// Minimal darkness of a marker against its local background, grey levels (0..255).
  float min_contrast = 18.f;
  /// Accepted blob area (full-frame detection) as a multiple of pi * radius^2.
  float min_area_ratio = 0.15f;
  float max_area_ratio = 4.0f;
  /// Largest ratio of the blob's principal axes (edges and stripes are elongated).
  float max_elongation = 2.2f;
  /// Smallest fraction of the bounding box the blob fills.
  float min_fill = 0.45f;
};

/// One detected marker.
struct Detection {
  cv::Point2f position;  // px, origin at the centre of the top-left pixel
  float contrast = 0.f;  // peak darkness below the local background, grey levels
  float radius = 0.f;    // equivalent radius of the thresholded core, px
};

/// Converts an 8-bit grey, BGR or BGRA image (or 16-bit grey, scaled) to 8-bit grey. Returns the input
/// itself when it is already 8-bit grey. Throws InvalidInput naming the type or size for anything else,
/// or for an empty image.
cv::Mat to_grey(const cv::Mat& image);

class MarkerDetector {
 public:
  explicit MarkerDetector(DetectorOptions options = {}) : options_(options) {}

  /// Marker radius used for an image of this width.
  float radius_for(int image_width) const;

  /// All marker candidates in an 8-bit grey frame (throws InvalidInput for another type).
  std::vector<Detection> detect(const cv::Mat& grey) const;

  /// Refines one marker near `predicted`, searching within `search_radius` px; nullopt if there is no
  /// dark spot of at least min_contrast (or it lies too close to the border). Only a window around
  /// `predicted` is read.
  std::optional<Detection> refine(const cv::Mat& grey, cv::Point2f predicted, float search_radius,
                                  float radius) const;

  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
};

}  // namespace tactile::tracking
