#pragma once
// Wide search: a marker under a sharp tip moves several times farther than its neighbours (25 px against their 3-6
// at 640x480), beyond the tracking's reach around its neighbours' fit. An untracked marker whose nearest neighbours
// are all tracked on a gel that moved, and surround it, is searched up to reach_fraction spacings from their fit
// (no farther than spread_factor x their own residuals from their fits: a marker departs from its neighbours' fit only
// where they depart from theirs). The only blob there that correlates with the disc at min_ncc or better and that no
// tracked marker holds is followed; found `frames` frames in a row (each within a tenth of a spacing of where the
// last put it), it becomes the marker's track.
#include <vector>

#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/marker_set.hpp"

namespace tactile::tracking {

struct WideSearchOptions {
  /// Frames in a row the blob must be followed (0: off).
  int frames = 3;
  float reach_fraction = 0.75f;
  float min_ncc = 0.93f;
  float spread_factor = 3.f;
  /// The neighbours must have moved at least this x the radius (median) from their rest positions.
  float moved_fraction = 0.3f;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

class WideSearch {
 public:
  explicit WideSearch(WideSearchOptions options = {}) : options_(options) { options_.validate(); }
  /// Searches the untracked markers of the set (after the consistency check: checks hold the residuals). Markers taken
  /// become tracked, their field position their find. Returns how many.
  int update(const PaddedFrame& frame, MarkerSet& set, const MarkerDetector& localiser);
  void reset() { leads_.clear(); }

 private:
  struct Lead {
    int hits = 0;
    cv::Point2f at{0, 0}, before{0, 0}, offset{0, 0};
    float score = 0.f;
  };
  WideSearchOptions options_;
  std::vector<Lead> leads_;
};

}  // namespace tactile::tracking
