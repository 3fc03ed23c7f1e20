#pragma once
// The markers' lattice: telling markers from the scene by the pattern they form. Markers are printed at a roughly
// regular spacing (square, hexagonal, or irregular after a dome's perspective), so each has neighbours about one
// local spacing away and none much closer; dark spots of the scene seen through a clear gel sit anywhere. Shared by
// the calibration (which measures the spacing and kind) and the reference (which selects a frame's markers).
#include <functional>
#include <opencv2/core/types.hpp>
#include <vector>

#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/marker_model.hpp"

namespace tactile::tracking {

struct LatticeOptions {
  /// Two candidates closer than this x the local spacing cannot both be markers: the better one is kept.
  float min_separation = 0.6f;
  /// A neighbour lies between these multiples of the local spacing.
  float neighbour_low = 0.55f;
  float neighbour_high = 1.6f;
  /// A candidate in no row, column or diagonal of three at equal steps that lies closer than this x that row's step
  /// to one that is, is a spot of the scene between markers (dropped). 0: off.
  float squeeze = 0.6f;
  /// With a basis: a candidate more than this x the local spacing from its site, where its neighbours agree on the
  /// site within half that, is off the lattice (a spot of the scene). On its site: within half of it.
  float site_fraction = 0.15f;
  /// With a basis: a candidate in no row of equal steps that lies between lattice steps from its neighbours by more
  /// than this (SiteFit::between) is a spot of the scene (a cell's centre; a dome's rim bends the lattice by less).
  float max_between = 0.42f;
  /// Neighbours a marker needs (fewer: an isolated spot of the scene). Applied repeatedly until stable.
  int min_neighbours = 2;
  /// Lattice completion: a missing neighbour's site (see missing_sites) is searched within this x the local spacing.
  float completion_reach = 0.3f;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

/// Median distance from each point to its nearest other point (0 for fewer than 2 points).
float median_spacing(const std::vector<cv::Point2f>& points);

/// The lattice step among points of which some are not on the lattice (spots of the scene): a point of a lattice lies
/// midway between two of its neighbours (in a row, a column or a diagonal), a scene spot seldom does. For each point
/// the shortest such symmetric pair among its nearest neighbours gives its step; the weighted median of the steps
/// (weights: the point's, e.g. its candidate quality) is the lattice step. 0 when no point has a symmetric pair.
float lattice_step(const std::vector<cv::Point2f>& points, const std::vector<float>& weights);

/// What kind of lattice points form: the spacing, and for square / hexagonal lattices the basis. `order` is how well
/// the directions to the nearest neighbours fit the kind (the mean resultant length of 4 x or 6 x their angles, 0..1).
struct LatticeShape {
  LatticeKind kind = LatticeKind::Irregular;
  float spacing = 0.f;
  std::array<cv::Point2f, 2> basis{cv::Point2f{0, 0}, cv::Point2f{0, 0}};
  float order = 0.f;
};
/// Square if the neighbour directions repeat every 90 degrees with order >= min_order, hexagonal if every 60, else
/// irregular.
LatticeShape measure_lattice(const std::vector<cv::Point2f>& points, float min_order = 0.75f);

/// Local spacing as a function of position (MarkerModel::spacing_at, or a constant while there is no model).
using SpacingAt = std::function<float(cv::Point2f)>;

/// Where a square or hexagonal lattice with steps `basis` puts each point, from its neighbours within 1.6 local
/// spacings: each neighbour n predicts n + B round(B^-1 (p - n)) (within two steps), the site is their median.
struct SiteFit {
  cv::Point2f site{0, 0};
  float residual = 0.f;   // distance of the point from its site, px
  float agreement = 0.f;  // median distance of the predictions from the site, px (large where the lattice bends)
  int votes = 0;          // predictions
  /// The median over the neighbours of how far the point lies between lattice steps from them (the larger fractional
  /// part of its offset in the basis: 0 on a site, 0.5 at a square cell's centre).
  float between = 0.f;
};
std::vector<SiteFit> site_fits(const std::vector<cv::Point2f>& points, const std::array<cv::Point2f, 2>& basis,
                               const SpacingAt& spacing_at);

/// The candidates that form the lattice (indices into `candidates`, best first): the best of any group closer than
/// min_separation x the local spacing, without the spots squeezed between markers (squeeze), and then only those with
/// at least min_neighbours neighbours among the kept. With the basis of a square or hexagonal lattice (a model's),
/// candidates on their lattice site win every conflict and those clearly off it (site_fraction) are dropped.
std::vector<size_t> select_on_lattice(const std::vector<Candidate>& candidates, const SpacingAt& spacing_at,
                                      const LatticeOptions& options = {},
                                      const std::array<cv::Point2f, 2>* basis = nullptr);

/// Where markers seem to be missing: for each marker with a neighbour at v (a neighbour distance away) and none near
/// -v, the site p - v (scaled by the ratio of the local spacings there and at p); sites within min_separation spacings of a marker or of each other are given once. Only sites
/// inside the image (margin px from its border).
std::vector<cv::Point2f> missing_sites(const std::vector<cv::Point2f>& markers, const SpacingAt& spacing_at,
                                       cv::Size image, float margin, const LatticeOptions& options = {});

}  // namespace tactile::tracking
