#include "tactile/tracking/frame_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

using detail::dist;
using detail::gather;

namespace {

// Whether a blob at p is held by one of the markers nb marked in ok (closer than min_sep to its position).
bool held_by(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> pos, cv::Point2f p,
             float min_sep) {
  for (int j : nb) {
    const auto uj = static_cast<size_t>(j);
    if (ok[uj] && dist(pos[uj], p) < min_sep) return true;
  }
  return false;
}

// How many of the markers nb marked in ok are displaced (pos - ref) within tol of d.
int displaced_like(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> ref,
                   std::span<const cv::Point2f> pos, cv::Point2f d, float tol) {
  int n = 0;
  for (int j : nb) {
    const auto uj = static_cast<size_t>(j);
    if (ok[uj] && dist(pos[uj] - ref[uj], d) <= tol) ++n;
  }
  return n;
}

struct Work {
  std::vector<cv::Point2f> found;
  std::vector<uint8_t> ok, weak;
  std::vector<float> score;
  std::vector<uint8_t> clean;
  std::vector<float> edge;
};

// A clean edge circle: 20 of the 24 rays or more agreeing within 0.03 radii RMS (FrameTrackingOptions::clean_*).
bool clean_edge(const Detection& d, float r, const FrameTrackingOptions& o) {
  return d.edge_rays >= o.clean_edge_rays && d.edge_rms <= o.clean_edge_rms * r;
}

float search_of(const MarkerSet& s, size_t i, const FrameTrackingOptions& o) {
  return std::max(1.f, o.search_fraction * s.spacing[i]);
}

// Steps 2-3 for the markers not yet found.
void search(const PaddedFrame& frame, const MarkerSet& s, std::span<const cv::Point2f> predicted,
            const MarkerDetector& loc, const FrameTrackingOptions& o, Work& w) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (w.ok[i]) continue;
    const float search = search_of(s, i, o), r = s.radius[i];
    auto d = frame.refine(loc, predicted[i], search, r);
    bool relaxed = false;
    if (!d && o.relaxed) {
      d = frame.refine(loc, predicted[i], 0.5f * search, r, true);
      if (d && dist(d->position, predicted[i]) > 0.5f * search) d.reset();
      if (d && !s.tracked[i] &&
          !(o.relaxed_edge_rms > 0.f && d->edge_rays >= o.relaxed_edge_rays && d->edge_rms <= o.relaxed_edge_rms * r)) {
        d.reset();
      }
      relaxed = d.has_value();
    }
    if (d && dist(d->position, predicted[i]) <= search + r) {
      w.found[i] = d->position;
      w.score[i] = d->score;
      w.ok[i] = 1;
      w.weak[i] = relaxed;
      w.clean[i] = clean_edge(*d, r, o);
      w.edge[i] = d->edge_radius;
    }
  }
}

// Never two markers on one blob: of two found closer than half their spacing, the one farther from its prediction
// is dropped.
int one_to_one(const MarkerSet& s, std::span<const cv::Point2f> predicted, Work& w) {
  int dropped = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!w.ok[i]) continue;
    for (int jj : s.neighbours[i]) {
      const auto j = static_cast<size_t>(jj);
      if (!w.ok[j] || dist(w.found[i], w.found[j]) >= 0.5f * std::min(s.spacing[i], s.spacing[j])) continue;
      ++dropped;
      if (dist(w.found[i], predicted[i]) <= dist(w.found[j], predicted[j])) {
        w.ok[j] = 0;
      } else {
        w.ok[i] = 0;
        break;
      }
    }
  }
  return dropped;
}

// Step 4: a step that disagrees with its found neighbours' steps has jumped to another blob.
int gate(const MarkerSet& s, std::span<const cv::Point2f> predicted, const FrameTrackingOptions& o, Work& w) {
  std::vector<uint8_t> keep = w.ok;
  std::vector<cv::Point2f> pts, vals;
  int dropped = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!w.ok[i]) continue;
    gather(o.quadratic_fits ? s.wide_neighbours[i] : s.neighbours[i], w.ok, s.reference, w.found, s.previous, pts,
           vals);
    if (pts.size() < 2) continue;  // no consensus to check against
    cv::Point2f fit;
    detail::local_fit_at(s.reference[i], pts, vals, s.spacing[i], fit);
    if (dist(w.found[i] - s.previous[i], fit) > o.gate_fraction * s.spacing[i]) keep[i] = 0, ++dropped;
  }
  w.ok = keep;
  return dropped + one_to_one(s, predicted, w);
}

// Step 5: missed markers searched where their found neighbours' displacements put them, ring by ring.
int grow(const PaddedFrame& frame, const MarkerSet& s, std::vector<cv::Point2f>& predicted, const MarkerDetector& loc,
         const FrameTrackingOptions& o, Work& w) {
  const size_t n = s.size();
  std::vector<cv::Point2f> pts, vals;
  int total = 0;
  for (int round = 0; round < o.growth_rounds; ++round) {
    std::vector<cv::Point2f> at(n);
    std::vector<uint8_t> want(n, 0);
    for (size_t i = 0; i < n; ++i) {
      if (w.ok[i]) continue;
      gather(s.neighbours[i], w.ok, s.reference, w.found, s.reference, pts, vals);
      if (pts.empty()) continue;
      cv::Point2f disp;
      detail::affine_at(s.reference[i], pts, vals, disp);
      at[i] = s.reference[i] + disp;
      want[i] = dist(at[i], predicted[i]) >= 0.5f;  // else searched there already
    }
    int added = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!want[i]) continue;
      predicted[i] = at[i];
      const float search = search_of(s, i, o);
      auto d = frame.refine(loc, at[i], search, s.radius[i]);
      if (!d || dist(d->position, at[i]) > search ||
          held_by(s.neighbours[i], w.ok, w.found, d->position, 0.5f * s.spacing[i])) {
        continue;
      }
      w.found[i] = d->position;
      w.score[i] = d->score;
      w.clean[i] = clean_edge(*d, s.radius[i], o);
      w.edge[i] = d->edge_radius;
      w.ok[i] = 2;  // found this round: a neighbour from the next round on
      ++added;
    }
    for (auto& v : w.ok) v = v ? 1 : 0;
    total += added;
    if (added == 0) break;
  }
  return total;
}

// Step 6: across a crease the field is two-sided; a marker the crease passes flips from one side's displacement to
// the other's, which neither the prediction nor the fit of neighbours straddling it follow.
int from_neighbours(const PaddedFrame& frame, const MarkerSet& s, const MarkerDetector& loc,
                    const FrameTrackingOptions& o, Work& w) {
  int added = 0;
  std::vector<cv::Point2f> tried;
  for (size_t i = 0; i < s.size(); ++i) {
    if (w.ok[i]) continue;
    const float search = search_of(s, i, o);
    tried.clear();
    std::optional<Detection> best;
    for (int jj : s.neighbours[i]) {
      const auto j = static_cast<size_t>(jj);
      if (!w.ok[j]) continue;
      const cv::Point2f at = s.reference[i] + (w.found[j] - s.reference[j]);
      bool again = false;
      for (const auto& t : tried) again = again || dist(t, at) < 0.5f * search;
      if (again) continue;
      tried.push_back(at);
      auto d = frame.refine(loc, at, search, s.radius[i]);
      if (!d || dist(d->position, at) > search || d->score < o.neighbour_ncc) continue;
      if (best && best->score >= d->score) continue;
      if (!held_by(s.wide_neighbours[i], w.ok, w.found, d->position, 0.5f * s.spacing[i]) &&
          displaced_like(s.neighbours[i], w.ok, s.reference, w.found, d->position - s.reference[i], search) >= 2) {
        best = d;
      }
    }
    if (!best) continue;
    w.found[i] = best->position;
    w.score[i] = best->score;
    w.clean[i] = clean_edge(*best, s.radius[i], o);
    w.edge[i] = best->edge_radius;
    w.ok[i] = 1;
    ++added;
  }
  return added;
}

}  // namespace

void FrameTrackingOptions::validate() const {
  const auto bad = [](const std::string& what) { throw InvalidInput("frame tracking options: " + what); };
  if (!(search_fraction > 0.f && search_fraction < 1.f)) bad("search_fraction must be in (0, 1)");
  if (!(gate_fraction > 0.f && gate_fraction < 2.f)) bad("gate_fraction must be in (0, 2)");
  if (growth_rounds < 0 || growth_rounds > 20) bad("growth_rounds must be 0..20");
  if (relaxed_edge_rays < 0 || relaxed_edge_rays > 24) bad("relaxed_edge_rays must be 0..24");
  if (!(relaxed_edge_rms >= 0.f && relaxed_edge_rms < 1.f)) bad("relaxed_edge_rms must be in [0, 1)");
  if (!(neighbour_ncc >= 0.f && neighbour_ncc <= 1.f)) bad("neighbour_ncc must be 0..1");
  if (!(min_contrast_fraction > 0.f && min_contrast_fraction <= 2.f)) bad("min_contrast_fraction must be in (0, 2]");
}

std::vector<cv::Point2f> predict(const MarkerSet& s) {
  std::vector<cv::Point2f> p(s.size());
  for (size_t i = 0; i < s.size(); ++i) p[i] = s.position[i] + (s.position[i] - s.previous[i]);
  return p;
}

FrameTrackingCounts track_markers(const PaddedFrame& frame, MarkerSet& s, std::span<const cv::Point2f> predicted_in,
                                  const MarkerDetector& loc, const FrameTrackingOptions& o) {
  const size_t n = s.size();
  if (predicted_in.size() != n) {
    throw InvalidInput("track_markers: " + std::to_string(predicted_in.size()) + " predictions for " +
                       std::to_string(n) + " markers");
  }
  s.previous = s.position;
  s.was_tracked = s.tracked;
  std::vector<cv::Point2f> predicted(predicted_in.begin(), predicted_in.end());
  Work w{std::vector<cv::Point2f>(n), std::vector<uint8_t>(n, 0), std::vector<uint8_t>(n, 0),
         std::vector<float>(n, 0.f), std::vector<uint8_t>(n, 0), std::vector<float>(n, 0.f)};
  FrameTrackingCounts c;
  search(frame, s, predicted, loc, o, w);
  const std::vector<cv::Point2f> first = w.found;  // a weak find stays weak only where no later pass moved it
  c.gated = gate(s, predicted, o, w);
  if (std::count(w.ok.begin(), w.ok.end(), 1) > 0) c.grown = grow(frame, s, predicted, loc, o, w);
  if (o.neighbour_ncc > 0.f) c.from_neighbours = from_neighbours(frame, s, loc, o, w);
  c.gated += one_to_one(s, predicted, w);
  for (size_t i = 0; i < n; ++i) {
    s.tracked[i] = w.ok[i];
    s.weak[i] = w.ok[i] && w.weak[i] && w.found[i] == first[i];
    s.score[i] = w.ok[i] ? w.score[i] : 0.f;
    s.clean[i] = w.ok[i] && w.clean[i];
    s.edge_now[i] = w.ok[i] ? w.edge[i] : 0.f;
    if (w.ok[i]) s.position[i] = w.found[i], ++c.found;
  }
  return c;
}

}  // namespace tactile::tracking
