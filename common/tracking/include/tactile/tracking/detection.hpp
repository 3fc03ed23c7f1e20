#pragma once
// Full-frame marker detection: every round dark blob of a marker's size in a frame, each located and scored like a
// tracked marker (MarkerDetector::refine: disc correlation, contrast, sub-pixel centre, edge circle).
//
// Blobs are the local maxima of the scale-normalised Laplacian of Gaussian, sigma^2 (Laplacian of G_sigma * I), at
// radii r = sigma sqrt(2) spaced by `scale_step` (a dark disc of radius r gives its largest response there). Maxima
// are taken per scale only, so a marker on a large dark patch of the scene is not suppressed by the patch's own,
// coarser response. Two candidates closer than `separation` x the larger radius are one blob: the better scored one
// (correlation x contrast) is kept.
//
// Used by the calibration (over a wide range of radii, no model yet) and by the reference (at the radii the marker
// model expects where each blob lies, inside the gel region). Not used per frame: tracking reads small windows only.
#include <opencv2/core.hpp>
#include <vector>

#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/marker_model.hpp"

namespace tactile::tracking {

struct DetectionOptions {
  /// Disc correlation (0..1) a blob needs to count as a marker candidate.
  float min_ncc = 0.6f;
  /// Darkness below the surround a candidate needs, grey levels; <= 0: the model's min_contrast (8 without one).
  float min_contrast = 0.f;
  /// Ratio between consecutive blob radii searched (> 1).
  float scale_step = 1.2f;
  /// Smallest Laplacian response (grey levels, scale-normalised) of a blob worth scoring.
  float min_response = 2.f;
  /// Two candidates closer than this x the larger radius are one blob.
  float separation = 1.2f;
  /// With a model: blob radii searched around the expected radius, as factors; and (model_range) a candidate's
  /// measured radius must lie within the model's radius range.
  float radius_low = 0.6f;
  float radius_high = 1.6f;
  bool model_range = true;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

/// A scored blob: the localiser's detection at the blob's scale.
struct Candidate {
  Detection detection;
  float scale = 0.f;  // the blob radius it was found at, px
  /// correlation x contrast: how marker-like it is (for choosing between candidates of one blob).
  float quality() const { return detection.score * detection.contrast; }
  /// The measured radius: the edge circle's where the radial edges found one, else the scale.
  float radius() const { return detection.edge_radius > 0.f ? detection.edge_radius : scale; }
};

/// The image the localiser reads: the grey frame itself for dark markers, its negative for bright ones.
cv::Mat marker_image(const cv::Mat& grey, Polarity polarity);

/// A frame padded by its border pixels (replicated) so that the localiser's windows fit around markers at the very
/// edge of the image (a GelSight's grid runs off all four sides). Coordinates in and out are the frame's own.
struct PaddedFrame {
  cv::Mat image;  // the padded marker image
  int pad = 0;
  cv::Size size{};  // the frame's own size
  PaddedFrame() = default;
  /// marker_grey: 8-bit grey (marker_image); pad enough for markers up to max_radius px.
  PaddedFrame(const cv::Mat& marker_grey, float max_radius);
  /// MarkerDetector::refine near p; nullopt also when the centre found lies off the frame.
  std::optional<Detection> refine(const MarkerDetector& localiser, cv::Point2f p, float search_radius, float radius,
                                  bool relaxed = false) const;
  bool empty() const { return image.empty(); }
};

/// Every blob of radius r_min..r_max (px) in an 8-bit grey image (dark markers; see marker_image) that the localiser
/// accepts. gel: only blobs inside it (nullptr: the whole image). Throws InvalidInput for a bad image or range.
std::vector<Candidate> find_blobs(const cv::Mat& grey, float r_min, float r_max, const MarkerDetector& localiser,
                                  const DetectionOptions& options = {}, const GelRegion* gel = nullptr);

/// The blobs the model takes for markers: inside its gel region, of radius radius_low..radius_high x the radius it
/// expects at each blob, at least its min_contrast dark. grey: the marker image (marker_image).
std::vector<Candidate> detect_markers(const cv::Mat& grey, const MarkerModel& model, const MarkerDetector& localiser,
                                      const DetectionOptions& options = {});

}  // namespace tactile::tracking
