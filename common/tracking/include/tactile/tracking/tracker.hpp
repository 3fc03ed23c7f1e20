#pragma once
// Marker tracking: the stages composed, frame by frame.
//
//   calibration (calibrate.hpp)      no marker model given: measured on the first calibration_frames frames
//   reference (reference.hpp)        the markers and their rest positions, from one good frame (+ steadiness)
//   frame tracking (frame_tracking)  each marker found again near its prediction
//   reach + fill (consistency, fill) tracks beyond the gel's reach dropped; markers not found estimated
//   consistency (consistency.hpp)    each marker against its neighbours: outliers replaced in the field, lost tracks
//   wide search (wide_search.hpp)    markers under a sharp tip, far from their neighbours' fit, found again
//   adoption (adoption.hpp)          markers missing from the reference joined to it once seen steadily
//   status                           covered / jump / implausible frames reported, never a normal field
//
// All stages read and write one MarkerSet (marker_set.hpp). The tracker knows nothing of fields: the Pipeline
// (pipeline.hpp) interpolates its field_positions().
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/tracking/adoption.hpp"
#include "tactile/tracking/calibrate.hpp"
#include "tactile/tracking/consistency.hpp"
#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/fill.hpp"
#include "tactile/tracking/frame_tracking.hpp"
#include "tactile/tracking/marker_model.hpp"
#include "tactile/tracking/marker_set.hpp"
#include "tactile/tracking/reference.hpp"
#include "tactile/tracking/wide_search.hpp"

namespace tactile::tracking {

enum class TrackingStatus : uint8_t {
  NoReference = 0,  // calibrating, or taking the reference (or no markers found to take it)
  Ok = 1,
  Covered = 2,      // (almost) no markers visible: positions held
  Jump = 3,         // a sudden large motion of the marker set (recovered by a whole-frame search, or a big step)
  BadInput = 4,     // the frame was unusable (empty, wrong type or size); nothing changed
  Implausible = 5,  // the markers' motion is physically absurd (most steps far beyond their neighbours'): not a field
};
/// "no_reference", "ok", "covered", "jump", "bad_input", "implausible".
std::string_view status_name(TrackingStatus s);

struct TrackerOptions {
  /// The sensor's marker model (a sensor profile's); nullopt: measured on the first calibration_frames frames. A model
  /// of another size is scaled to the frames (same aspect ratio).
  std::optional<MarkerModel> model;
  /// Frames of the automatic calibration (>= 1).
  int calibration_frames = 5;
  CalibrationOptions calibration;
  ReferenceOptions reference;
  FrameTrackingOptions tracking;
  ConsistencyOptions consistency;
  FillOptions fill;
  AdoptionOptions adoption;
  WideSearchOptions wide_search;
  /// Below this share of markers found, the sensor counts as covered.
  float covered_fraction = 0.2f;
  /// Below this share found, a whole-frame search for a global shift is tried.
  float reacquire_fraction = 0.5f;
  /// A median step above this x the median spacing is a Jump.
  float jump_fraction = 0.4f;
  /// More than this share of the found markers stepping beyond gate_fraction spacings from their neighbours' steps,
  /// lost by the consistency check, or beyond the gel's reach: Implausible.
  float implausible_fraction = 0.5f;
  /// Neighbours per marker in the local fits.
  int neighbours = 6;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

struct TrackingStats {
  TrackingStatus status = TrackingStatus::NoReference;
  int tracked = 0;   // markers found in this frame
  int filled = 0;    // markers estimated from their neighbours
  int outliers = 0;  // tracked markers replaced by their neighbours' fit in the field
  int expected = 0;  // markers in the reference
  int reference_frames_left = 0;
  float median_step = 0.f;     // px, median motion of the found markers since the last frame
  ReferenceQuality reference;  // of the reference in use (markers, share of the gel, poor)
  std::string message;         // why, for every status but Ok; the reference's quality when it is poor
};

class MarkerTracker {
 public:
  explicit MarkerTracker(TrackerOptions options = {}, DetectorOptions localiser = {});

  /// Processes one frame (8-bit grey, or anything to_grey() accepts). Never throws for bad frames: an empty, wrongly
  /// typed or wrongly sized image (after a reference exists) gives status BadInput.
  TrackingStats update(const cv::Mat& image);
  /// Take a new reference from the next frames (a different image size is then accepted).
  void request_reference();
  /// Measure the marker model again (automatic models only; a given model is kept) and take a new reference.
  void request_calibration();
  /// Use the given positions as the reference for images of this size, without a reference phase. radius: the
  /// markers' radius, px (0: the model's at each marker, or a tenth of their median spacing without a model).
  /// Throws InvalidInput for an empty list, non-finite positions or a bad size.
  void set_reference(std::span<const cv::Point2f> reference, cv::Size image, float radius = 0.f);

  bool has_reference() const { return !set_.empty(); }
  /// Increases every time a new reference is installed (fields before and after are not comparable).
  uint64_t reference_version() const { return reference_version_; }
  /// Increases when the reference markers change: a new reference, or markers adopted into it (appended; fields before
  /// and after stay comparable).
  uint64_t marker_set_version() const { return marker_set_version_; }
  cv::Size image_size() const { return image_size_; }
  std::span<const cv::Point2f> reference() const { return set_.reference; }
  /// Current positions (found or filled), one per reference marker.
  std::span<const cv::Point2f> positions() const { return set_.position; }
  /// 1 if the marker was found in the last frame, 0 if filled.
  std::span<const uint8_t> tracked() const { return set_.tracked; }
  /// The positions the field is made from: positions() with inconsistent markers replaced by their neighbours' fit.
  std::span<const cv::Point2f> field_positions() const { return set_.field_position; }
  /// What the last frame's checks made of each marker. Empty before the first tracked frame.
  std::span<const MarkerCheckInfo> checks() const { return set_.checks; }
  /// Each marker's radius, px.
  std::span<const float> radii() const { return set_.radius; }
  const MarkerSet& markers() const { return set_; }
  /// Median marker spacing and radius of the reference, px.
  float spacing() const { return set_.median_spacing; }
  float marker_radius() const;
  /// The marker model in use (given, scaled, or calibrated); nullopt while calibrating.
  const std::optional<MarkerModel>& model() const { return model_; }
  const TrackingStats& last_stats() const { return stats_; }
  const TrackerOptions& options() const { return options_; }
  const MarkerDetector& detector() const { return localiser_; }
  const Adoption& adoption() const { return adoption_; }

 private:
  bool ensure_model(const cv::Mat& grey);
  void use_model(MarkerModel m);
  void install(const Reference& r, const cv::Mat& marker_grey);
  void track(const PaddedFrame& frame);
  bool reacquire(const PaddedFrame& frame, std::span<const cv::Point2f> predicted, cv::Point2f& shift);

  TrackerOptions options_;
  DetectorOptions localiser_options_;
  MarkerDetector localiser_;
  std::optional<MarkerModel> model_;
  bool given_model_ = false;
  std::vector<cv::Mat> calibration_frames_;
  std::optional<ReferenceBuilder> builder_;
  bool collecting_ = true;
  MarkerSet set_;
  TrackingStats stats_;
  ReferenceQuality quality_;
  cv::Size image_size_{};
  uint64_t reference_version_ = 0;
  uint64_t marker_set_version_ = 0;
  Adoption adoption_;
  WideSearch wide_search_;
};

}  // namespace tactile::tracking
