#pragma once
// Scores the tracking pipeline on simulated episodes (tactile::sim ground truth): marker position error,
// field RMSE, fraction of visible markers tracked, identity swaps. Shared by the acceptance tests and the
// benchmark.
#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "tactile/sim/episode.hpp"
#include "tactile/sim/simulator.hpp"
#include "tactile/tracking/interpolate.hpp"
#include "tactile/tracking/pipeline.hpp"

namespace tactile::tracking::eval {

struct Score {
  std::vector<float> position_error;  // px, tracked markers (matched to truth) in every scored frame
  double field_se = 0;                // sum of squared error vector lengths vs truth.field
  double field_clean_se = 0;          // same vs the noise-free field
  double field_marker_se = 0;         // same vs the field of the true markers (interpolate_field on truth)
  long field_cells = 0;
  long visible = 0;          // visible true markers over the scored frames
  long visible_tracked = 0;  // of those, tracked by their own track
  long swaps = 0;            // tracked markers sitting on another marker (> half the spacing off)
  long frames = 0;
  long spurious_reference = 0;  // reference markers that are not markers
  long bad_status = 0;          // scored frames with a status other than Ok

  void add(const Score& o) {
    position_error.insert(position_error.end(), o.position_error.begin(), o.position_error.end());
    field_se += o.field_se;
    field_clean_se += o.field_clean_se;
    field_marker_se += o.field_marker_se;
    field_cells += o.field_cells;
    visible += o.visible;
    visible_tracked += o.visible_tracked;
    swaps += o.swaps;
    frames += o.frames;
    spurious_reference += o.spurious_reference;
    bad_status += o.bad_status;
  }
  double median_error() const {
    if (position_error.empty()) return NAN;
    auto v = position_error;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  double percentile_error(double q) const {
    if (position_error.empty()) return NAN;
    auto v = position_error;
    const auto k = static_cast<long>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<size_t>(k)];
  }
  double field_rmse() const { return field_cells ? std::sqrt(field_se / static_cast<double>(field_cells)) : NAN; }
  double field_clean_rmse() const {
    return field_cells ? std::sqrt(field_clean_se / static_cast<double>(field_cells)) : NAN;
  }
  double field_marker_rmse() const {
    return field_cells ? std::sqrt(field_marker_se / static_cast<double>(field_cells)) : NAN;
  }
  double tracked_fraction() const {
    return visible ? static_cast<double>(visible_tracked) / static_cast<double>(visible) : NAN;
  }
};

/// What a tracker under test reports per frame.
struct Output {
  std::span<const cv::Point2f> reference, positions;
  std::span<const uint8_t> tracked;
  const Field* field = nullptr;
  bool ok = true;
};

/// Scores one frame. match[i] is the true marker of reference marker i (-1: none), set up on the first
/// scored frame from the reference.
inline void score_frame(const sim::FrameTruth& t, const Output& o, float spacing, std::vector<int>& match, Score& s) {
  // Markers adopted into the reference later are appended (MarkerTracker::adopt_markers): only they are matched
  // then; a shorter reference is a new one.
  if (match.size() != o.reference.size()) {
    const size_t from = match.size() < o.reference.size() ? match.size() : 0;
    match.resize(from);
    match.resize(o.reference.size(), -1);
    for (size_t i = from; i < o.reference.size(); ++i) {
      float best = 0.3f * spacing;
      for (size_t j = 0; j < t.marker_ref_px.size(); ++j) {
        const float d = std::hypot(o.reference[i].x - t.marker_ref_px[j].x, o.reference[i].y - t.marker_ref_px[j].y);
        if (d < best) {
          best = d;
          match[i] = static_cast<int>(j);
        }
      }
      if (match[i] < 0) ++s.spurious_reference;
    }
  }
  std::vector<uint8_t> covered(t.marker_px.size(), 0);
  for (size_t i = 0; i < match.size(); ++i) {
    if (match[i] < 0) continue;
    const auto j = static_cast<size_t>(match[i]);
    if (!o.tracked.empty() && !o.tracked[i]) continue;
    const float e = std::hypot(o.positions[i].x - t.marker_px[j].x, o.positions[i].y - t.marker_px[j].y);
    if (e > 0.5f * spacing) {
      ++s.swaps;
      continue;
    }
    if (t.marker_visible[j]) {
      s.position_error.push_back(e);
      covered[j] = 1;
    }
  }
  for (size_t j = 0; j < t.marker_px.size(); ++j) {
    if (!t.marker_visible[j]) continue;
    ++s.visible;
    s.visible_tracked += covered[j];
  }
  if (o.field) {
    // The ground-truth field the way every producer makes fields: the shared interpolation applied to
    // the true marker positions (all markers, visible or not). The simulator's own field samples the
    // physics between markers too, finer than any marker lattice can resolve.
    const GridSpec grid = GridSpec::from_bounds(o.field->bounds, o.field->rows, o.field->cols);
    const Field truth_markers = interpolate_field(t.marker_ref_px, t.marker_px, {}, grid);
    for (size_t g = 0; g < o.field->size(); ++g) {
      const double mx = o.field->dx[g] - truth_markers.dx[g], my = o.field->dy[g] - truth_markers.dy[g];
      s.field_marker_se += mx * mx + my * my;
      const double ex = o.field->dx[g] - t.field.dx[g], ey = o.field->dy[g] - t.field.dy[g];
      s.field_se += ex * ex + ey * ey;
      const double cx = o.field->dx[g] - t.field_clean.dx[g], cy = o.field->dy[g] - t.field_clean.dy[g];
      s.field_clean_se += cx * cx + cy * cy;
    }
    s.field_cells += static_cast<long>(o.field->size());
  }
  if (!o.ok) ++s.bad_status;
  ++s.frames;
}

/// Runs a fresh Pipeline over an episode, scoring every frame after the lead-in.
inline Score run_pipeline(const sim::Episode& ep, int lead_in, PipelineOptions options = {}) {
  Pipeline p(options);
  Score s;
  std::vector<int> match;
  FrameResult r;
  for (size_t f = 0; f < ep.images.size(); ++f) {
    p.process(ep.images[f], r);
    if (static_cast<int>(f) < lead_in || !p.tracker().has_reference()) continue;
    Output o{p.tracker().reference(), p.tracker().positions(), p.tracker().tracked(), &r.field,
             r.stats.status == TrackingStatus::Ok};
    score_frame(ep.truth[f], o, p.tracker().spacing(), match, s);
  }
  return s;
}

}  // namespace tactile::tracking::eval
