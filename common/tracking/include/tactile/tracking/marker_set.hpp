#pragma once
// The one set of markers every tracking stage reads and writes: per marker its reference (rest) position, its own
// radius and contrast, its neighbours, and what the current frame made of it. A marker's index is its identity for
// the lifetime of a reference.
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <string_view>
#include <vector>

namespace tactile::tracking {

/// What the last frame's stages made of one marker (diagnostics, pictures and the field's choice of samples).
enum class MarkerCheck : uint8_t {
  Tracked = 0,   // found and consistent with its neighbours
  Filled = 1,    // not found: estimated from its neighbours
  Replaced = 2,  // found, but off its neighbours' fit: the fit stands in for it in the field
  Lost = 3,      // found far off its neighbours' fit: the track had left its marker; estimated, searched again
  Trusted = 4,   // found off its neighbours' fit but a clean disc: measured, in the field as found
  Kept = 5,      // found far off the fit, displaced like neighbours on one side of it (a crease): in the field
};
/// "tracked", "filled", "replaced", "lost", "trusted", "kept".
std::string_view check_name(MarkerCheck c);

struct MarkerCheckInfo {
  MarkerCheck check = MarkerCheck::Tracked;
  /// Distance of the found position from its neighbours' fit, px (0 without a fit or when not found).
  float residual = 0.f;
  /// The neighbours' own residuals (median), px: how uneven the field is there.
  float spread = 0.f;
  /// Where the neighbours' fit puts the marker, px (valid when has_fit).
  cv::Point2f fit{0, 0};
  bool has_fit = false;
};

struct MarkerSet {
  // Per marker, fixed while the reference holds.
  std::vector<cv::Point2f> reference;  // rest position, px
  std::vector<float> radius;           // the marker's own radius, px
  std::vector<float> contrast;         // its darkness in the reference frame, grey levels
  std::vector<float> spacing;          // distance to its nearest reference neighbour, px
  std::vector<float> edge_radius;      // its edge circle's radius when it joined the reference (0: its edge was not
                                       // clean then), px
  std::vector<std::vector<int>> neighbours;       // the nearest reference markers (`near` of them)
  std::vector<std::vector<int>> wide_neighbours;  // twice as many (quadratic fits)
  float median_spacing = 0.f;
  int near = 6;  // neighbours per marker

  // Per marker, this frame.
  std::vector<cv::Point2f> position;        // found, or estimated from the neighbours
  std::vector<cv::Point2f> previous;        // the last frame's
  std::vector<uint8_t> tracked;             // 1: found in this frame
  std::vector<uint8_t> was_tracked;         // tracked in the last frame (position - previous is a measured step)
  std::vector<uint8_t> weak;                // found by the relaxed tests only
  std::vector<float> score;                 // disc correlation of this frame's find (0: not found)
  std::vector<uint8_t> clean;               // this frame's find shows a clean edge circle (the scene touches it not)
  std::vector<float> edge_now;              // the radius of its edge circle, px (0: no circle found)
  std::vector<cv::Point2f> field_position;  // the position the field uses (a consistent neighbours' fit for outliers)
  std::vector<MarkerCheckInfo> checks;

  size_t size() const { return reference.size(); }
  /// Builds the neighbour lists and spacings from the reference positions.
  void build_neighbours();
  bool empty() const { return reference.empty(); }
  cv::Point2f displacement(size_t i) const { return position[i] - reference[i]; }
  /// Installs markers: their rest positions, where they are now (empty: at rest), everything tracked, neighbour
  /// lists of `near` (and 2 x near) markers. radius / contrast: one per marker, or empty (then `default_radius`, 0).
  void reset(std::vector<cv::Point2f> reference, std::vector<cv::Point2f> now, std::vector<float> radius,
             std::vector<float> contrast, float default_radius, int near = 6, std::vector<float> edge_radius = {});
  /// Appends a marker (adopted into the reference): its rest position, where it is now (tracked in this frame), its
  /// radius and contrast. The neighbour lists are rebuilt.
  void append(cv::Point2f reference, cv::Point2f now, float radius, float contrast, int near = 6,
              float edge_radius = 0.f);
  /// Markers whose measured position the field may use: tracked, and not replaced by their neighbours' fit.
  bool measured(size_t i) const { return tracked[i] && field_position[i] == position[i]; }
};

}  // namespace tactile::tracking
