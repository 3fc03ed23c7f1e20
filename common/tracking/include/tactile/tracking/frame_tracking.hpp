#pragma once
// Frame-to-frame tracking: each marker of the set found again in a new frame, reading only small windows around where
// it is expected.
//
//  1. prediction: the last position plus the last measured step (constant velocity);
//  2. search: the localiser (MarkerDetector::refine, with the marker's own radius) within search_fraction x the
//     marker's spacing of the prediction;
//  3. relaxed search: a marker tracked in the last frame that the strict tests miss (dark clutter touching it) is
//     searched with the relaxed tests near its prediction; one not tracked in the last frame must then also show a
//     clean edge circle (relaxed_edge_rms);
//  4. gating: a step that disagrees with the fit of its found neighbours' steps by more than gate_fraction spacings
//     has jumped to another blob: dropped;
//  5. growth: markers still missing are searched where the fit of their found neighbours' displacements puts them,
//     in rounds (the found ones help the next round): a patch that moved too far for the prediction is recovered
//     from its border;
//  6. neighbours' displacements: markers still missing are searched where each found neighbour's own displacement
//     puts them, taken as a clean disc displaced like two neighbours or more (one side of a crease);
//  7. one-to-one: two markers found closer than half a spacing (one blob): the one farther from its prediction is
//     dropped.
// Markers not found keep tracked = 0 here; the fill stage estimates them.
#include <span>
#include <vector>

#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/marker_set.hpp"

namespace tactile::tracking {

struct FrameTrackingOptions {
  /// Search radius around the prediction, x the marker's spacing.
  float search_fraction = 0.3f;
  /// Largest disagreement of a step with its neighbours' steps' fit, x the spacing.
  float gate_fraction = 0.25f;
  /// Growth rounds (0: none).
  int growth_rounds = 4;
  /// Relaxed search for markers tracked in the last frame (false: off).
  bool relaxed = true;
  /// A marker not tracked in the last frame found by the relaxed tests only: its edge circle needs at least
  /// relaxed_edge_rays of 24 rays agreeing with an RMS of at most relaxed_edge_rms x its radius (0: never taken so).
  int relaxed_edge_rays = 16;
  float relaxed_edge_rms = 0.06f;
  /// Step 6: the disc correlation a find needs (0: off).
  float neighbour_ncc = 0.9f;
  /// A find needs this x the model's min_contrast (MarkerTracker sets the localiser's threshold from it).
  float min_contrast_fraction = 0.4f;
  /// A find's edge is clean (MarkerSet::clean) with at least clean_edge_rays of 24 rays agreeing within
  /// clean_edge_rms x the radius (RMS).
  int clean_edge_rays = 20;
  float clean_edge_rms = 0.03f;
  /// Quadratic local fits where the neighbours surround a marker (else affine).
  bool quadratic_fits = true;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

struct FrameTrackingCounts {
  int found = 0;            // markers found in the frame
  int grown = 0;            // of those, by the growth
  int from_neighbours = 0;  // by step 6
  int gated = 0;            // finds dropped by the gating or the one-to-one test
};

/// Finds the set's markers in `frame` around `predicted` (one per marker): writes position (for markers found),
/// tracked, weak and score; leaves the others' positions unchanged. The localiser's thresholds are the strict tests;
/// MarkerDetector::refine's relaxed mode gives the relaxed ones.
FrameTrackingCounts track_markers(const PaddedFrame& frame, MarkerSet& set, std::span<const cv::Point2f> predicted,
                                  const MarkerDetector& localiser, const FrameTrackingOptions& options = {});

/// The constant-velocity prediction: position + (position - previous) (for a marker not found, previous and position
/// are its estimates from the neighbours, so it moves with them).
std::vector<cv::Point2f> predict(const MarkerSet& set);

}  // namespace tactile::tracking
