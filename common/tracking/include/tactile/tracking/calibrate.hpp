#pragma once
// Calibration: a sensor's marker model measured from its frames (marker_model.hpp).
//
// For each polarity (dark, then bright markers): blobs of any size from 1.5 px to a twelfth of the image are found on
// each analysed frame (find_blobs) and followed from frame to frame (within 3 px at 320x240); those found in at least
// min_support of the frames whose motion agrees with their neighbours' are candidates (a spot of a scene moving
// behind a clear gel moves on its own; markers move with the gel); the marker radius is the mode of the candidates' radii (weighted by
// how marker-like each is); the candidates of about that radius that form a lattice (select_on_lattice) are the
// markers, with the radius fitted over the image (perspective) and the selection repeated at the local radius and
// spacing; sites where the lattice misses a neighbour are searched with looser tests (markers over a dark part of the
// scene). The polarity whose markers form the larger, more regular lattice wins. The model's spacing, lattice kind,
// gel region (the markers' hull widened by half a spacing), lighting and edge blur are measured on those markers.
//
// A single frame is enough; more frames (a second of footage, or frames spread over a recording) make the support
// test effective against a moving scene.
#include <optional>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "tactile/tracking/detection.hpp"
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/lattice.hpp"
#include "tactile/tracking/marker_model.hpp"

namespace tactile::tracking {

struct CalibrationOptions {
  /// At most this many frames are analysed, spread evenly over those given.
  int max_frames = 12;
  /// Blob radii searched, px; <= 0: 1.5 px x max(1, width / 640) and a twelfth of the smaller image side.
  float min_radius = 0.f;
  float max_radius = 0.f;
  /// A candidate must be found (at one place) in at least this fraction of the analysed frames.
  float min_support = 0.5f;
  /// The polarity to look for; nullopt: both, the better lattice wins.
  std::optional<Polarity> polarity;
  /// Fewer markers than this: no model (InvalidInput).
  int min_markers = 4;
  DetectionOptions detection;
  LatticeOptions lattice;
  DetectorOptions localiser;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

/// What the calibration saw, per polarity tried.
struct CalibrationTry {
  Polarity polarity = Polarity::Dark;
  int blobs = 0;       // blobs found over all analysed frames
  int candidates = 0;  // found at one place in enough frames
  int markers = 0;     // forming the lattice
  int completed = 0;   // of those, found at a missing neighbour's site
  float order = 0.f;   // LatticeShape::order
  float score = 0.f;   // the markers' summed quality, correlation x contrast (the larger score wins)
};

struct Calibration {
  MarkerModel model;
  std::vector<CalibrationTry> tries;
  int frames = 0;  // analysed
  /// The chosen markers' radii and contrasts (in the order of model.sites), for reports and pictures.
  std::vector<float> radii, contrasts;
  /// 1 where the marker was found at a missing neighbour's site (lattice completion).
  std::vector<uint8_t> completed;
};

/// Measures the marker model on frames of one sensor (8-bit grey, BGR or BGRA, all one size). Throws InvalidInput for
/// no frames, frames of different sizes or types to_grey() refuses, or fewer than min_markers markers found.
Calibration calibrate(std::span<const cv::Mat> frames, const CalibrationOptions& options = {});

/// A picture of the calibration on a frame: the markers found (circles of their measured radius, green; those found
/// at a completed site yellow), the gel region (blue) and a line of text with the model's summary.
cv::Mat draw_calibration(const cv::Mat& frame, const Calibration& calibration);

}  // namespace tactile::tracking
