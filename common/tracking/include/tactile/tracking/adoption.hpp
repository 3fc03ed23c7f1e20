#pragma once
// Adoption: markers missing from the reference (hidden by the scene while it was taken, over a part of the scene as
// dark as their ink) joined to it once they are seen. The reference lattice's holes (a step from a marker with none
// there, inside the lattice; with `outer`, also one step beyond its edge) are searched where the gel's motion around
// them puts them (the affine fit of their tracked neighbours' displacements). A marker found there in `frames` frames
// in a row, held by no tracked marker, whose rest estimates (position minus that displacement) agree within
// steady_fraction x its radius and lie within site_fraction x the spacing of the hole's lattice site, is appended to
// the marker set at the mean of those estimates: its reference is where it rests, so fields before and after agree.
#include <vector>

#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/lattice.hpp"
#include "tactile/tracking/marker_model.hpp"
#include "tactile/tracking/marker_set.hpp"

namespace tactile::tracking {

struct AdoptionOptions {
  /// Frames in a row a hole's marker must be found (0: no adoption); on a still gel, still_frames.
  int frames = 3;
  int still_frames = 2;
  /// Its rest estimates agree within this x its radius.
  float steady_fraction = 0.1f;
  /// ... and lie within this x the spacing of the hole's site.
  float site_fraction = 0.2f;
  /// On a moving gel, within this x the spacing (the neighbours' fit places a moving site less well, and a spot of
  /// the scene near it is likelier than on a still gel).
  float moving_site_fraction = 0.15f;
  /// The gel around a hole is still while its tracked neighbours are displaced less than this x the radius, in median;
  /// on a moving gel a find needs a disc correlation of at least moving_ncc.
  float still_fraction = 0.3f;
  float moving_ncc = 0.8f;
  /// A find needs a clean edge circle: at least clean_edge_rays of 24 rays agreeing within clean_edge_rms x the radius
  /// (0 rays: not needed).
  int clean_edge_rays = 20;
  float clean_edge_rms = 0.03f;
  /// Holes one step beyond the lattice's edge too (a row hidden while the reference was taken), up to gel_margin x
  /// the spacing outside the model's gel region (measured on a few frames, it may have missed a row: a gel pressed
  /// out of shape while they were taken); the region grows by the markers adopted. Never within a radius of the
  /// image's border.
  bool outer = true;
  float gel_margin = 0.6f;
  /// Holes beyond the gel region are adopted only when at least this many of them are steady together (a row of
  /// markers the region missed; a spot of the scene past a gel's edge is rarely in company).
  int outside_together = 3;
  /// A hole not found for this many frames in a row is searched only every 4th frame (cost).
  int idle_after = 10;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

class Adoption {
 public:
  explicit Adoption(AdoptionOptions options = {}) : options_(options) { options_.validate(); }
  /// The holes of a new reference (its markers, the model's local spacing and gel region).
  void reset(const MarkerSet& set, const MarkerModel& model);
  /// Searches the holes in this frame; appends the markers adopted to `set` (MarkerSet::append). Returns how many.
  int update(const PaddedFrame& frame, MarkerSet& set, const MarkerDetector& localiser);
  size_t holes() const { return holes_.size(); }
  /// The holes' lattice sites (reference coordinates), for diagnostics.
  std::vector<cv::Point2f> hole_sites() const {
    std::vector<cv::Point2f> v;
    for (const auto& h : holes_) v.push_back(h.site);
    return v;
  }

 private:
  void grow_gel(const MarkerSet& set, size_t first_new);
  void adopt(MarkerSet& set, size_t hole);  // appends holes_[hole]'s marker at its steady rest, drops the hole
  struct Hole {
    cv::Point2f site;             // lattice site, reference coordinates
    float radius = 0.f, spacing = 0.f;
    std::vector<int> near;        // nearest reference markers
    std::vector<cv::Point2f> rest;  // rest estimates of the frames in a row it was found
    std::vector<float> contrast;
    cv::Point2f found{0, 0};  // where it was found in the last frame
    float edge = 0.f;         // and its clean edge circle's radius there (0: not clean)
    int still_run = 0;        // frames in a row it was found on a still gel
    int misses = 0;
    bool outside = false;     // beyond the model's gel region (within gel_margin)
    bool ready = false;       // steady (outside the gel region: waiting for outside_together others)
    cv::Point2f ready_rest{0, 0};
  };
  void add_holes(const MarkerSet& set, size_t first_new);
  AdoptionOptions options_;
  MarkerModel model_;
  std::vector<Hole> holes_;
  long frame_ = 0;
};

}  // namespace tactile::tracking
