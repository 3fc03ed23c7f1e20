#pragma once
// Hole filling: markers not found in a frame (covered by the object, hidden by the scene, off their tests) estimated
// from the found ones, so every marker has a position and is searched there next frame. The field does not use these
// estimates (the interpolation bridges the holes from the measured markers); the tracking does.
#include "tactile/tracking/marker_set.hpp"

namespace tactile::tracking {

struct FillOptions {
  /// An estimate farther than this x the spacing from the marker's rest position is replaced by the found markers'
  /// median displacement (0: no bound).
  float max_displacement_fraction = 1.5f;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

/// Each untracked marker placed where the affine fit of its tracked neighbours' displacements puts it (the tracked
/// markers' median displacement without tracked neighbours, or beyond the bound); held where nothing was found at all.
/// Returns the number filled.
int fill_missing(MarkerSet& set, const FillOptions& options = {});

}  // namespace tactile::tracking
