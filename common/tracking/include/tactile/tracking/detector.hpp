#pragma once
// Localisation of one dark marker of known radius with a sub-pixel centre, reading a small window only (the
// full-frame detection that finds markers in the first place is detection.hpp; bright markers are localised on the
// negative image, detection.hpp's marker_image).
//
// Local refinement (used per marker and per frame, in a small window only; the default, NCC mode):
// hill-climb the normalised cross-correlation with a dark-disc template from the prediction (robust: the
// score and contrast decide whether a marker is there), then a least-squares fit of a blurred dark disc
// over a local background plane at the peak (precise: see DetectorOptions::subpixel_fit).
// Centroid mode (min_ncc <= 0): climb from the prediction to the nearest dark spot (or, if that fails,
// start from the darkest marker-sized spot within the search radius), fit a plane to the surrounding
// annulus as the local background (refitted without outliers), and take the darkness-weighted centroid of
// the pixels darker than half the peak darkness; two iterations.
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace tactile::tracking {

struct DetectorOptions {
  /// Minimal darkness of a marker against its local background, grey levels (0..255).
  float min_contrast = 12.f;
  /// Accepted blob area (full-frame detection) as a multiple of pi * radius^2.
  float min_area_ratio = 0.15f;
  float max_area_ratio = 4.0f;
  /// Largest ratio of the blob's principal axes (edges and stripes are elongated).
  float max_elongation = 2.6f;
  /// Smallest fraction of the bounding box the blob fills.
  float min_fill = 0.45f;
  /// Pixels darker than this fraction of the peak darkness form the marker's core (centroid weights).
  float core_level = 0.5f;
  /// Largest fraction of the surrounding annulus allowed to be as dark as the core (edges, corners and
  /// stripes of the scene have dark surroundings; markers do not).
  float max_ring_dark = 0.3f;
  /// Localisation by normalised cross-correlation with a dark-disc template of the marker's radius
  /// (hill-climbed from the prediction, sub-pixel by a parabola through the peak); a marker needs at
  /// least this score. <= 0: the darkness-centroid method instead (faster, but pulled by dark clutter).
  float min_ncc = 0.6f;
  /// NCC mode without subpixel_fit: polish the correlation peak with two darkness-centroid steps when they
  /// stay within 0.75 px of it (better on plain backgrounds, slightly worse behind strongly textured
  /// objects).
  bool polish = false;
  /// NCC mode: refine the correlation peak by a least-squares fit (Gauss-Newton, robust weights) of a
  /// blurred dark disc over a local background, I(x) = B(x) - A(x) m(|x - p|; r, s) with B and A planes
  /// (the ink darkens a brighter scene more) and m the disc of radius r blurred by s; fitted: p, r, B, A.
  /// Kept when it converges near the peak with a plausible radius and contrast; otherwise the peak.
  /// Measured on the simulator's typical (cluttered, textured) scenes: median error 0.07 px against the
  /// peak's 0.14 (320x240) and 0.24 (640x480).
  bool subpixel_fit = true;
  /// NCC mode: the final sub-pixel position from the marker's edge, ray by ray (after subpixel_fit, from its result):
  /// along 24 rays from the centre, where the profile crosses midway between the marker's interior on that ray and the
  /// scene just outside it (r + s .. r + s + 0.75 px); a circle fitted to the 24 crossings (weighted by their contrast
  /// squared, rays off by more than twice the median residual dropped), two rounds; kept within half a radius of the
  /// start. Each ray compares the ink with the scene on its own side, so a scene that differs around the marker (a
  /// checker edge, a dark patch beside it) does not pull the centre as the fit's plane background does. Measured
  /// (bin/loc_tracking, typical scenes, p90 / p99 error): 640x480 0.138 / 0.67 px against the fit's 0.284 / 1.54;
  /// 320x240 0.123 / 0.32 against 0.202 / 0.92 (medians 0.062 / 0.063 against 0.068 / 0.067).
  bool radial_edges = true;
  /// Relaxed refinement (refine's relaxed, for markers whose identity is known): a disc correlation below the relaxed
  /// threshold (0.8 x min_ncc) but at least edge_ncc is accepted when the radial edges' circle is clean on the rays that
  /// see the marker: at least edge_ncc_rays of 24 agreeing, their RMS at most edge_ncc_rms radii (with the relaxed
  /// contrast test as before). Dark clutter over part of a marker's surround takes the template's correlation down to
  /// 0.40-0.48 while its free side still fits a circle within 0.01-0.02 r on 15-18 rays (640x480 noncontact episodes:
  /// most markers lost on a still gel). Acceptance (640x480 | 320x240 slip: field RMSE, tracked, swaps): 0.267 px,
  /// 98.353 %, 0 | 0.162 px, 99.265 %, 0 without; 0.259 px, 98.721 %, 0 | 0.162 px, 99.437 %, 0 with (docs/tracking.md,
  /// variants there). Needs radial_edges. 0: off.
  float edge_ncc = 0.3f;
  int edge_ncc_rays = 12;
  float edge_ncc_rms = 0.04f;
  /// Likewise, relaxed, a contrast below the relaxed test (0.7 x min_contrast) but at least edge_contrast x min_contrast
  /// needs that clean edge circle (a marker over a dark part of the scene, its edge still round: 640x480 breaking contact
  /// seed 6001). Acceptance (640x480 | 320x240 slip: field RMSE, tracked, swaps): 0.258 px, 98.804 %, 0 | 0.162 px,
  /// 99.446 %, 0 without; 0.258 px, 98.839 %, 0 | 0.161 px, 99.462 %, 0 with (docs/tracking.md). 0: off.
  float edge_contrast = 0.5f;
  /// Optical blur of the markers' edges (Gaussian sigma, px) for the fit; <= 0: measured by the tracker on
  /// the reference markers (estimate_blur), 0.15 x the marker radius until then (the simulated sensor's
  /// 0.9 px at 640x480).
  float blur_sigma = 0.f;
};

/// One detected marker.
struct Detection {
  cv::Point2f position;  // px, origin at the centre of the top-left pixel
  float contrast = 0.f;  // peak darkness below the local background, grey levels
  float radius = 0.f;    // equivalent radius of the thresholded core (centroid mode) or the template's, px
  float score = 0.f;     // template correlation (NCC mode), 0..1
  // The radial edges' circle (DetectorOptions::radial_edges; 0 when they were not run or failed): rays that agree with
  // it (of 24), its radius and the RMS of their crossings about it, px.
  int edge_rays = 0;
  float edge_radius = 0.f;
  float edge_rms = 0.f;
};

/// Converts an 8-bit grey, BGR or BGRA image (or 16-bit grey, scaled) to 8-bit grey. Returns the input
/// itself when it is already 8-bit grey. Throws InvalidInput naming the type or size for anything else,
/// or for an empty image.
cv::Mat to_grey(const cv::Mat& image);

class MarkerDetector {
 public:
  explicit MarkerDetector(DetectorOptions options = {}) : options_(options) {}

  /// Refines one marker near `predicted`, searching within `search_radius` px; nullopt if there is no
  /// dark spot of at least min_contrast (or it lies too close to the border). Only a window around
  /// `predicted` is read.
  /// relaxed: looser shape tests (elongation x1.6, dark annulus up to 0.6, contrast x0.7; in NCC mode correlation x0.8;
  /// correlation down to edge_ncc or contrast down to edge_contrast with a clean edge circle), for markers whose
  /// identity is already known (tracking), e.g. a marker touched by a dark edge of the scene.
  std::optional<Detection> refine(const cv::Mat& grey, cv::Point2f predicted, float search_radius, float radius,
                                  bool relaxed = false) const;

  /// The markers' edge blur (Gaussian sigma, px) measured on markers at these positions: the median, over
  /// up to 60 of them, of a fit like subpixel_fit's with the blur free as well. <= 0 if fewer than 5 fits
  /// succeed.
  float estimate_blur(const cv::Mat& grey, const std::vector<cv::Point2f>& positions, float radius) const;
  /// Changes DetectorOptions::blur_sigma (the tracker sets the measured blur).
  void set_blur_sigma(float sigma) { options_.blur_sigma = sigma; }

  const DetectorOptions& options() const { return options_; }

 private:
  std::optional<Detection> converge(const cv::Mat& grey, cv::Point2f start, float radius, bool relaxed) const;
  DetectorOptions options_;
};

}  // namespace tactile::tracking
