#pragma once
// The reference: which markers there are and where they rest, from as little as one good frame.
//
// On the first frame, the markers the model expects are detected (detect_markers: inside the gel, at the radius the
// model expects there, at least its contrast dark) and those forming the lattice are kept (select_on_lattice at the
// model's local spacing); holes of the lattice are searched with looser tests (a marker over a dark part of the
// scene). The candidates are then followed through the next frames - 1 frames, and one that moves relative to its
// neighbours (by more than max_relative_motion spacings from their fit) is a spot of the scene and is dropped:
// steadiness is judged against the neighbours, not absolutely, so a reference can be taken while the gel is already
// pressed or moving. A marker's reference is the mean of its finds (each taken back by the markers' common motion
// since the first frame); the tracking goes on from its position in the last frame.
//
// Its quality is the number of markers against the model's count and the share of the gel their hull covers. A poor
// reference (below min_share or min_coverage) is flagged (MarkerTracker reports it), never silently used; one below
// half of those marks (a covered sensor, a frame torn by the camera) is taken again on the next frames, up to
// `attempts` times, before the last is used. Markers missing from a reference are adopted later (adoption.hpp).
#include <optional>
#include <string>
#include <vector>

#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/lattice.hpp"
#include "tactile/tracking/marker_model.hpp"

namespace tactile::tracking {

struct ReferenceOptions {
  /// Frames a reference is taken over (>= 1; 1: the first frame alone).
  int frames = 3;
  /// A candidate that moves relative to its neighbours by more than this x its spacing over the frames is dropped.
  float max_relative_motion = 0.02f;
  /// On a moving gel (its neighbours' fit moved more than min_relative_motion_px) a field is not affine over a few
  /// spacings: the limit grows to moving_motion_fraction x the neighbours' motion, up to moving_relative_motion x
  /// its spacing.
  float moving_motion_fraction = 1.f;
  float moving_relative_motion = 0.1f;
  /// ... and by at least this many px (localisation noise).
  float min_relative_motion_px = 0.3f;
  /// A reference is poor below this share of the model's markers, or of the gel's area covered by the markers' hull
  /// (widened by half a spacing).
  float min_share = 0.8f;
  float min_coverage = 0.7f;
  /// Attempts at a reference that is not poor before a poor one is used (flagged).
  int attempts = 3;
  /// Fewer markers than this is no reference at all (the attempt is repeated).
  int min_markers = 4;
  /// Search the lattice's holes with looser tests.
  bool complete = true;
  /// A candidate whose edge is not a clean circle (at least clean_edge_rays of 24 rays agreeing, RMS at most
  /// clean_edge_rms x its radius: the scene touches it and biases its centre) is left to the adoption (0 rays: off).
  int clean_edge_rays = 0;
  float clean_edge_rms = 0.03f;
  /// Candidates need this x the model's min_contrast (a marker over a darker part of the scene keeps less contrast
  /// than the calibration saw; the lattice and steadiness tests tell the scene's spots). Unless detection.min_contrast
  /// is set.
  float min_contrast_fraction = 0.4f;
  DetectionOptions detection;
  LatticeOptions lattice;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

struct ReferenceQuality {
  int markers = 0;        // in the reference
  int expected = 0;       // the model's count (its sites)
  float coverage = 0.f;   // share of the gel region covered, 0..1
  int attempts = 0;       // references taken until this one
  bool poor = false;      // below min_share or min_coverage (used after `attempts` tries)
  /// "24 of 25 markers, 92 % of the gel" (+ ", poor" when it is).
  std::string summary() const;
};

struct Reference {
  std::vector<cv::Point2f> positions;  // rest positions (the field's zero)
  std::vector<cv::Point2f> current;    // where they are in the last reference frame (the tracking goes on from here)
  std::vector<float> radius, contrast;
  std::vector<float> edge_radius;  // the edge circle's radius where it was clean in the first frame, else 0
  ReferenceQuality quality;
};

/// Takes a reference from the frames offered to it, one at a time.
class ReferenceBuilder {
 public:
  ReferenceBuilder(MarkerModel model, ReferenceOptions options = {}, DetectorOptions localiser = {});
  /// Offers one frame (the padded marker image). true: a reference is ready (result()); the builder then starts over.
  bool add(const PaddedFrame& frame);
  /// Starts over (the next frame is the first of a new reference).
  void restart();
  const Reference& result() const { return result_; }
  /// What it is doing, for stats: "taking reference (frame 2 of 3, 26 candidates)", "reference poor (...): retrying".
  const std::string& status() const { return status_; }
  int frames_left() const { return options_.frames - collected_; }
  const MarkerModel& model() const { return model_; }
  const ReferenceOptions& options() const { return options_; }

 private:
  bool finish();
  MarkerModel model_;
  ReferenceOptions options_;
  MarkerDetector localiser_;
  int collected_ = 0;
  int attempt_ = 0;
  std::vector<std::vector<cv::Point2f>> tracks_;  // per candidate, its position in each frame so far
  std::vector<std::vector<uint8_t>> found_;       // and whether the strict tests found it there
  std::vector<float> radius_, contrast_, edge_;
  std::vector<int> misses_;
  Reference result_;
  std::string status_;
};

/// The share of the gel region (model.gel; the whole image without one) covered by the convex hull of `markers`
/// widened by half the model's local spacing, 0..1.
float gel_coverage(const std::vector<cv::Point2f>& markers, const MarkerModel& model);

}  // namespace tactile::tracking
