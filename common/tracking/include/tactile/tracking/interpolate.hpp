#pragma once
// Interpolation of marker displacements onto the field grid: the one piece of code every producer of
// fields uses (the displacement pipeline, the dataset tool from ground-truth markers, the simulator).
//
// Definition (Lagrangian): cell (r, c) holds the displacement in pixels, current - reference, of the gel
// point whose REFERENCE position is grid point (r, c). The sample sites are the markers' reference
// positions, so the interpolation weights depend only on the reference and on which markers are valid,
// and are computed once and reused for every frame.
//
// Method: thin-plate spline (kernel r^2 log r plus an affine part) through the valid markers' displacements,
// with optional smoothing. It reproduces any affine motion (translation, rotation by small angles, uniform
// dilation) exactly, extrapolates smoothly (affinely) outside the markers' hull, so no NaN ever appears,
// and degrades gracefully when markers are missing: a missing marker only removes one sample site.
// Fewer than 3 valid markers (or collinear ones): inverse-distance weighting; none: a zero field.
#include <cstdint>
#include <memory>
#include <opencv2/core/types.hpp>
#include <span>
#include <vector>

#include "tactile/core/field.hpp"
#include "tactile/tracking/grid.hpp"

namespace tactile::tracking {

struct InterpolationOptions {
  /// Thin-plate smoothing (regularisation) in units of the squared grid half-diagonal; 0 = exact
  /// interpolation through the markers. Small values (1e-4..1e-2) suppress marker jitter.
  double smoothing = 0.0;
  bool operator==(const InterpolationOptions&) const = default;
};

/// Interpolation weights for one reference and one set of valid markers, applied to any number of frames.
/// Cost: construction O(n^3 + n^2 * cells) (about 1-3 ms for 180 markers), apply O(n * cells).
class FieldInterpolator {
 public:
  FieldInterpolator() = default;
  /// reference: the markers' reference positions (px); valid: one flag per marker (empty = all valid).
  /// Throws InvalidInput if valid has another length than reference, a reference position of a valid
  /// marker is not finite, or the grid is invalid.
  FieldInterpolator(std::span<const cv::Point2f> reference, std::span<const uint8_t> valid, const GridSpec& grid,
                    InterpolationOptions options = {});

  /// Field of the displacements current - reference. current must have the reference's length (throws
  /// InvalidInput otherwise); entries of invalid markers are ignored; a non-finite current position of a
  /// valid marker throws InvalidInput.
  Field apply(std::span<const cv::Point2f> current) const;
  void apply(std::span<const cv::Point2f> current, Field& out) const;
  /// Same, from displacements (current - reference) given directly.
  void apply_displacements(std::span<const cv::Point2f> displacement, Field& out) const;
  /// The field of the markers flagged in `known` only (one flag per reference marker; empty = all): exactly the
  /// field of a FieldInterpolator built with `known` as validity, without rebuilding the weights (the values
  /// at the other sites are solved from the spline, O(m^3 + m n) for m of them). Entries of markers not
  /// known are ignored. Fewer than 3 known (or the inverse-distance fallback): the given values are used.
  void apply(std::span<const cv::Point2f> current, std::span<const uint8_t> known, Field& out) const;
  void apply_displacements(std::span<const cv::Point2f> displacement, std::span<const uint8_t> known,
                           Field& out) const;

  /// The interpolator for `reference` = this one's reference with markers appended (all valid; markers adopted
  /// by the tracker): the same weights as built from scratch (to rounding), from this one's in O(m n cells)
  /// for m added markers instead of O(n^3 + n^2 cells). Anything else (another prefix, an invalid marker in
  /// this one, the inverse-distance fallback), or an extension whose rounding has grown (chained extensions amplify
  /// it: checked on the affine reproduction and the new rows of the system's inverse): built from scratch.
  FieldInterpolator extended(std::span<const cv::Point2f> reference) const;

  const GridSpec& grid() const { return grid_; }
  size_t markers() const { return reference_.size(); }
  size_t valid_markers() const { return index_.size(); }
  /// True if built for this reference, validity and grid (used to reuse weights).
  bool matches(std::span<const cv::Point2f> reference, std::span<const uint8_t> valid, const GridSpec& grid,
               const InterpolationOptions& options) const;

 private:
  struct Weights;
  std::vector<cv::Point2f> reference_;
  std::vector<uint8_t> valid_;
  std::vector<int> index_;  // indices of valid markers, in weight column order
  GridSpec grid_;
  InterpolationOptions options_;
  std::shared_ptr<const Weights> weights_;  // immutable once built: copies share it
};

/// The standalone form: the field of current - reference at the grid points (see the definition above).
/// Reuses the weights of the previous call on the same thread when reference, valid, grid and options
/// are unchanged, so calling it per frame of one episode costs only the apply step.
Field interpolate_field(std::span<const cv::Point2f> reference, std::span<const cv::Point2f> current,
                        std::span<const uint8_t> valid, const GridSpec& grid, InterpolationOptions options = {});

/// Where the markers support a field: beyond their hull a spline extrapolates affinely and grows without bound
/// (a block of markers lost at one side leaves a corner of the grid to a tilt of the rest). A cell farther than
/// `margin` spacings outside the hull of the measured markers' reference positions is blended towards the mean
/// displacement of its `nearest` measured markers, fully so at `margin + ramp` spacings: it takes what the markers
/// nearest to it show, never a trend carried past them.
struct SupportOptions {
  float margin = 0.5f;
  float ramp = 1.0f;
  int nearest = 3;
  bool enabled = true;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

/// Applies SupportOptions to `field` (its own bounds give the cells' positions): reference and current positions of
/// the markers, `known` the measured ones, `spacing` the markers' spacing (px). Fewer than 3 known markers: unchanged.
void limit_to_support(Field& field, std::span<const cv::Point2f> reference, std::span<const cv::Point2f> current,
                      std::span<const uint8_t> known, float spacing, const SupportOptions& options = {});

/// limit_to_support for a stream of frames: which cells lie beyond the support, their weights and nearest markers
/// are kept while the reference, the known markers, the grid and the spacing stay the same (the usual frame).
class FieldSupport {
 public:
  explicit FieldSupport(SupportOptions options = {}) : options_((options.validate(), options)) {}
  void apply(Field& field, std::span<const cv::Point2f> reference, std::span<const cv::Point2f> current,
             std::span<const uint8_t> known, float spacing);

 private:
  struct Cell {
    size_t index;
    float weight;
    std::vector<size_t> nearest;  // marker indices
  };
  SupportOptions options_;
  std::vector<cv::Point2f> reference_;
  std::vector<uint8_t> known_;
  GridBounds bounds_{};
  int rows_ = 0, cols_ = 0;
  float spacing_ = 0.f;
  bool valid_ = false;
  std::vector<Cell> cells_;
};

}  // namespace tactile::tracking
