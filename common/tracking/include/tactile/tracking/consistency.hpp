#pragma once
// Consistency: every found marker against its neighbours. The gel is a continuum, so a marker's displacement agrees
// with the smooth fit of its neighbours' (local_fit: quadratic where they surround it, else affine), up to how uneven
// the field is there (the neighbours' own residuals, `spread`). A track that departs from it has been pulled by the
// scene (a dark edge touching the marker) or has left its marker:
//  - off the fit by more than max(floor, spread_factor x spread) (the floor alone on a still patch, where the field is
//    flat): replaced by the fit in the field (field_position),
//    still tracked; unless its disc correlation is at least trusted_ncc (a clean marker where the field is steeper
//    than the fit: measured, in the field as found);
//  - farther than lost_fraction x its spacing: lost (untracked, placed at the fit, searched there next frame), unless
//    it is displaced like two neighbours or more with a clean disc (one side of a crease: the fit straddles it);
//  - farther than max_displacement_fraction x its spacing from its rest position: lost (no gel moves a marker that
//    far; a track that slid down the lattice): drop_beyond_reach, before the fill stage.
// The fits leave out the markers found by the relaxed tests only. (A track far off bends its neighbours' fits too, so
// they may be replaced beside it; robust fits were tried and made the fields of steep contacts worse.)
#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/marker_set.hpp"

namespace tactile::tracking {

struct ConsistencyOptions {
  /// Residuals below this x the marker's radius are localisation noise.
  float floor = 0.07f;
  /// Residuals up to this x the neighbours' median residual are the field's own unevenness.
  float spread_factor = 3.f;
  /// On a still patch (the neighbours displaced less than this x the radius, in median) nothing but the floor excuses
  /// a residual (0: the spread everywhere).
  float still_fraction = 0.3f;
  /// Farther off the fit than this x the spacing: lost.
  float lost_fraction = 0.3f;
  /// A track off its fit (not far) stays in the field when it shows a clean edge circle within this fraction of the
  /// radius its edge had when it joined the reference (0: off), or correlates with its disc at trusted_ncc (0: off).
  float trusted_edge = 0.03f;
  float trusted_ncc = 0.f;
  /// A track excused by the spread but off its fit by more than excused_edge_floor x the radius whose edge radius
  /// differs from its marker's by more than this fraction is replaced (0: off).
  float excused_edge = 0.1f;
  float excused_edge_floor = 0.17f;
  /// A track far off its fit displaced like two neighbours or more with at least this correlation is kept (0: off).
  float crease_ncc = 0.9f;
  /// ... displaced within this x the spacing of theirs.
  float crease_tolerance = 0.3f;
  /// Farther than this x the spacing from its rest position: lost (0: no bound).
  float max_displacement_fraction = 1.5f;
  bool quadratic_fits = true;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

struct ConsistencyCounts {
  int outliers = 0;  // replaced by their neighbours' fit in the field
  int lost = 0;      // tracks dropped
};

/// Drops the tracks farther than max_displacement_fraction x their spacing from their rest positions (tracked = 0,
/// position back to the last frame's, for the fill stage). Returns how many. Called before fill_missing.
int drop_beyond_reach(MarkerSet& set, const ConsistencyOptions& options = {});

/// Checks the tracked markers of the set: writes field_position and checks, drops lost tracks (tracked = 0, position
/// at the fit). Untracked markers get check Filled.
ConsistencyCounts check_consistency(MarkerSet& set, const ConsistencyOptions& options = {});

}  // namespace tactile::tracking

namespace tactile::tracking {

/// Tracks far off their neighbours' fit (more than lost_fraction spacings) that the spread excused (a steep field: the
/// edge of an object pressed into the gel): a clean marker found where the fit puts it, held by no tracked neighbour,
/// takes the track over (the track had stayed on a spot of the scene while its marker moved on). Returns how many.
int verify_far_tracks(const PaddedFrame& frame, MarkerSet& set, const MarkerDetector& localiser,
                      const ConsistencyOptions& options = {});

}  // namespace tactile::tracking
