#pragma once
// The per-frame displacement pipeline: camera frame -> markers (calibrate, reference, track) -> 30x30 field.
// Used by the displacement service, tactile-track, tactile-view and the dataset tool.
#include <opencv2/core.hpp>
#include <optional>

#include "tactile/core/field.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/grid.hpp"
#include "tactile/tracking/interpolate.hpp"
#include "tactile/tracking/profile.hpp"
#include "tactile/tracking/tracker.hpp"

namespace tactile::tracking {

struct PipelineOptions {
  DetectorOptions detector;
  TrackerOptions tracker;
  InterpolationOptions interpolation;
  /// No extrapolation far beyond the measured markers' hull (limit_to_support).
  SupportOptions support;
  /// Field grid; nullopt: the profile's grid (scaled to the frames), else GridSpec::inset(image size).
  std::optional<GridSpec> grid;
  /// The sensor's profile: its marker model (unless tracker.model is set) and field grid. nullopt: the model is
  /// measured on the first frames (TrackerOptions::calibration_frames).
  std::optional<SensorProfile> profile;
};

struct FrameResult {
  /// The field of the frame. NoReference / BadInput: a zero field (do not publish it as a measurement);
  /// Covered / Implausible: the last field held (do not publish Implausible as a measurement); otherwise measured.
  /// Never larger than the largest displacement of the markers it is made from.
  Field field;
  TrackingStats stats;
};

class Pipeline {
 public:
  explicit Pipeline(PipelineOptions options = {});

  /// Processes one frame (8-bit grey, BGR, BGRA or 16-bit grey). Never throws for a bad frame: the
  /// result then has status BadInput and a message.
  FrameResult process(const cv::Mat& image);
  void process(const cv::Mat& image, FrameResult& out);
  /// Take a new reference over the next frames.
  void request_reference() { tracker_.request_reference(); }

  const MarkerTracker& tracker() const { return tracker_; }
  MarkerTracker& tracker() { return tracker_; }
  /// The grid in use (nullopt before the first reference when none was configured).
  std::optional<GridSpec> grid() const;
  const PipelineOptions& options() const { return options_; }

 private:
  PipelineOptions options_;
  MarkerTracker tracker_;
  FieldInterpolator interpolator_;
  uint64_t interpolator_version_ = 0;  // the tracker's marker_set_version() the interpolator was made for
  std::optional<GridSpec> grid_;
  std::vector<uint8_t> known_;
  FieldSupport support_;  // markers the field is made from (tracked and consistent with their neighbours)
  Field held_;                  // the last measured field (held while covered or implausible)
};

}  // namespace tactile::tracking
