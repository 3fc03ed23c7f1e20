#pragma once
// What a sensor's markers look like, measured from its footage (tactile::tracking::calibrate) rather than assumed:
// their polarity, their radius and how it changes over the image (markers shrink towards a dome's rim), the lattice
// they form and its spacing, where the gel is in the image, and the lighting. Every other stage reads its scales from
// here: the detector's blob sizes and contrast threshold, the reference's spacing tests, the tracker's search radii.
// A MarkerModel is part of a sensor profile (profile.hpp) and is written by `tactile calibrate`.
#include <array>
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace tactile::tracking {

/// Markers darker than the gel around them (ink dots: FingerVision, GelSight) or brighter (reflective dots).
enum class Polarity : uint8_t { Dark = 0, Bright = 1 };
/// "dark", "bright".
std::string_view polarity_name(Polarity p);
/// Parses "dark" / "bright"; throws InvalidInput naming the text otherwise.
Polarity parse_polarity(std::string_view text);

/// How the markers are laid out: a square (or rectangular) lattice, a hexagonal one, or neither.
enum class LatticeKind : uint8_t { Square = 0, Hexagonal = 1, Irregular = 2 };
/// "square", "hexagonal", "irregular".
std::string_view lattice_name(LatticeKind k);
LatticeKind parse_lattice(std::string_view text);

/// A smooth function over the image, a quadratic in the normalised coordinates u = x / width, v = y / height:
/// f = c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2. Used for the marker radius (perspective makes it vary).
struct QuadraticField {
  std::array<float, 6> c{0, 0, 0, 0, 0, 0};
  float at(cv::Point2f p, cv::Size image) const;
  /// A constant field.
  static QuadraticField constant(float value);
  /// Least-squares fit to values at points (a constant where there are fewer than 12 points or they do not span
  /// the image in both directions); one robust refit without the points off by more than 3 x the median residual.
  static QuadraticField fit(const std::vector<cv::Point2f>& points, const std::vector<float>& values, cv::Size image);
};

/// The part of the image that is gel: a polygon (image pixels, in order). Markers are only looked for inside it;
/// the rim, the housing and the world seen past the gel's edge lie outside.
struct GelRegion {
  std::vector<cv::Point2f> polygon;
  /// Whether p is inside (or within `margin` px outside) the polygon. An empty polygon contains everything.
  bool contains(cv::Point2f p, float margin = 0.f) const;
  /// Polygon area, px^2 (0 for an empty polygon).
  double area() const;
};

struct MarkerModel {
  /// The image size the model was measured at; scaled_to() gives the model for another size.
  cv::Size image_size{};
  Polarity polarity = Polarity::Dark;
  /// Median marker radius, px, and the range that contains nearly all markers (the 5th and 95th percentiles of the
  /// measured radii, widened by 15 %).
  float radius = 0.f;
  float radius_min = 0.f;
  float radius_max = 0.f;
  /// Marker radius over the image (a constant where it does not vary measurably).
  QuadraticField radius_field;
  LatticeKind lattice = LatticeKind::Irregular;
  /// Median distance from a marker to its nearest neighbour, px.
  float spacing = 0.f;
  /// Square and hexagonal lattices: the two shortest lattice steps (px), the first within 45 degrees of +x.
  std::array<cv::Point2f, 2> basis{cv::Point2f{0, 0}, cv::Point2f{0, 0}};
  /// The markers' rest positions found by the calibration (px): how many there are and where.
  std::vector<cv::Point2f> sites;
  GelRegion gel;
  /// Lighting: median grey level of the gel around the markers, and its spread (median absolute deviation).
  float background = 0.f;
  float background_spread = 0.f;
  /// Median darkness of a marker below its surround, grey levels (for bright markers: brightness above it), and the
  /// smallest a marker may have and still be taken for one.
  float contrast = 0.f;
  float min_contrast = 0.f;
  /// Optical blur of the markers' edges (Gaussian sigma, px); 0: unknown (measured on the reference).
  float blur_sigma = 0.f;

  /// Radius expected at p (radius_field clamped to [radius_min, radius_max]).
  float radius_at(cv::Point2f p) const;
  /// Nearest-neighbour spacing expected at p: spacing scaled like the radius there (perspective shrinks both).
  float spacing_at(cv::Point2f p) const;
  /// Expected number of markers: sites.size().
  size_t markers() const { return sites.size(); }
  /// The model for images of another size (all lengths scaled by the width ratio). Throws InvalidInput when the
  /// aspect ratio differs by more than 2 % (a crop, not a resize).
  MarkerModel scaled_to(cv::Size size) const;
  /// The model for the left-right mirror image of the sensor's images.
  MarkerModel mirrored() const;
  /// Throws InvalidInput naming the first bad value (sizes, radii, spacing, contrast not positive and finite, a
  /// radius range that does not contain the radius, a polygon with fewer than 3 points, sites off the image).
  void validate() const;
  bool empty() const { return radius <= 0.f; }
};

/// A short human-readable summary: "dark markers, radius 4.5 px (2.6..6.6), square lattice spacing 57 px, 24 sites,
/// gel 78 % of the image".
std::string describe(const MarkerModel& m);

}  // namespace tactile::tracking
