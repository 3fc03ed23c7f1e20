#include "tactile/tracking/consistency.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

using detail::dist;

void ConsistencyOptions::validate() const {
  const auto bad = [](const std::string& what) { throw InvalidInput("consistency options: " + what); };
  if (!(floor >= 0.f && std::isfinite(floor))) bad("floor must be >= 0");
  if (!(spread_factor >= 0.f && std::isfinite(spread_factor))) bad("spread_factor must be >= 0");
  if (!(still_fraction >= 0.f && std::isfinite(still_fraction))) bad("still_fraction must be >= 0");
  if (!(lost_fraction > 0.f && lost_fraction < 5.f)) bad("lost_fraction must be in (0, 5)");
  if (!(trusted_ncc >= 0.f && trusted_ncc <= 1.f)) bad("trusted_ncc must be 0..1");
  if (!(crease_ncc >= 0.f && crease_ncc <= 1.f)) bad("crease_ncc must be 0..1");
  if (!(max_displacement_fraction >= 0.f && std::isfinite(max_displacement_fraction))) {
    bad("max_displacement_fraction must be >= 0 (0: no bound)");
  }
}

int drop_beyond_reach(MarkerSet& s, const ConsistencyOptions& o) {
  if (o.max_displacement_fraction <= 0.f) return 0;
  int dropped = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.tracked[i] && dist(s.position[i], s.reference[i]) > o.max_displacement_fraction * s.spacing[i]) {
      s.tracked[i] = 0;
      s.position[i] = s.previous[i];  // the fill stage estimates it
      ++dropped;
    }
  }
  return dropped;
}

ConsistencyCounts check_consistency(MarkerSet& s, const ConsistencyOptions& o) {
  o.validate();
  const size_t n = s.size();
  ConsistencyCounts c;
  s.field_position = s.position;
  s.checks.assign(n, {});
  for (size_t i = 0; i < n; ++i) {
    if (!s.tracked[i]) s.checks[i].check = MarkerCheck::Filled;
  }
  // Every marker's residual from the fit of its tracked neighbours.
  std::vector<uint8_t> use(n);
  for (size_t i = 0; i < n; ++i) use[i] = s.tracked[i] && !s.weak[i];
  std::vector<float> resid(n, 0.f);
  std::vector<cv::Point2f> fit(n);
  std::vector<uint8_t> has_fit(n, 0);
  std::vector<cv::Point2f> pts, vals;
  std::vector<float> local;
  const auto fit_all = [&] {
    for (size_t i = 0; i < n; ++i) {
      has_fit[i] = 0;
      detail::gather(o.quadratic_fits ? s.wide_neighbours[i] : s.neighbours[i], use, s.reference, s.position,
                     s.reference, pts, vals);
      if (pts.size() < 4) continue;
      cv::Point2f d;
      detail::local_fit_at(s.reference[i], pts, vals, s.spacing[i], d);
      fit[i] = s.reference[i] + d;
      has_fit[i] = 1;
      resid[i] = dist(s.position[i], fit[i]);
    }
  };
  const auto spread_of = [&](size_t i) {
    local.clear();
    for (int j : s.neighbours[i]) {
      const auto uj = static_cast<size_t>(j);
      if (has_fit[uj] && use[uj]) local.push_back(resid[uj]);
    }
    return detail::median_of(local);
  };
  fit_all();
  std::vector<float> moved;
  for (size_t i = 0; i < n; ++i) {
    if (!s.tracked[i] || !has_fit[i]) continue;
    float spread = spread_of(i);
    const float floor = o.floor * s.radius[i];
    if (o.still_fraction > 0.f && spread > 0.f) {
      // On a still patch (its neighbours displaced less than still_fraction x its radius, in median) the field is
      // flat: no unevenness excuses a track off its fit.
      moved.clear();
      for (int j : s.neighbours[i]) {
        const auto uj = static_cast<size_t>(j);
        if (s.tracked[uj]) moved.push_back(dist(s.position[uj], s.reference[uj]));
      }
      if (moved.size() >= 3 && detail::median_of(moved) < o.still_fraction * s.radius[i]) spread = 0.f;
    }
    s.checks[i].residual = resid[i];
    s.checks[i].fit = fit[i];
    s.checks[i].has_fit = true;
    s.checks[i].spread = spread;
    if (resid[i] <= std::max(floor, o.spread_factor * spread)) {
      // Excused by the neighbours' spread (a steep field), yet clearly off its fit with an edge of another size than
      // its marker's: a round spot of the scene the track has taken.
      const bool other_edge = o.excused_edge > 0.f && resid[i] > o.excused_edge_floor * s.radius[i] &&
                              s.edge_radius[i] > 0.f && s.edge_now[i] > 0.f &&
                              std::abs(s.edge_now[i] - s.edge_radius[i]) > o.excused_edge * s.edge_radius[i];
      if (!other_edge) continue;  // consistent (or excused)
      s.field_position[i] = fit[i];
      s.checks[i].check = MarkerCheck::Replaced;
      ++c.outliers;
      continue;
    }
    const bool far = resid[i] > o.lost_fraction * s.spacing[i];
    if (far && o.crease_ncc > 0.f && s.score[i] >= o.crease_ncc) {
      // One side of a crease: displaced like at least two neighbours.
      int like = 0;
      const cv::Point2f d = s.position[i] - s.reference[i];
      const float tol = o.crease_tolerance * s.spacing[i];
      for (int j : s.neighbours[i]) {
        const auto uj = static_cast<size_t>(j);
        like += s.tracked[uj] && dist(s.position[uj] - s.reference[uj], d) <= tol;
      }
      if (like >= 2) {
        s.checks[i].check = MarkerCheck::Kept;
        continue;
      }
    }
    // A clean marker where the field is steeper than the fit: its edge is a clean circle of the radius it had when
    // it joined the reference (clutter that biases a track changes the edge it shows), or its disc correlation is
    // high (trusted_ncc).
    const bool own_edge = o.trusted_edge > 0.f && s.clean[i] && s.edge_radius[i] > 0.f &&
                          std::abs(s.edge_now[i] - s.edge_radius[i]) <= o.trusted_edge * s.edge_radius[i];
    if (!far && (own_edge || (o.trusted_ncc > 0.f && s.score[i] >= o.trusted_ncc))) {
      s.checks[i].check = MarkerCheck::Trusted;
      continue;
    }
    s.field_position[i] = fit[i];
    s.checks[i].check = MarkerCheck::Replaced;
    ++c.outliers;
    if (far) {
      s.checks[i].check = MarkerCheck::Lost;
      s.tracked[i] = 0;
      s.position[i] = fit[i];
      s.previous[i] = fit[i];
      ++c.lost;
      --c.outliers;
    }
  }
  return c;
}

int verify_far_tracks(const PaddedFrame& frame, MarkerSet& s, const MarkerDetector& loc, const ConsistencyOptions& o) {
  int refound = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const MarkerCheckInfo& c = s.checks[i];
    if (!s.tracked[i] || !c.has_fit || c.residual <= o.lost_fraction * s.spacing[i]) continue;
    if (c.check == MarkerCheck::Kept) continue;  // one side of a crease
    const float search = 0.3f * s.spacing[i];
    const auto d = frame.refine(loc, c.fit, search, s.radius[i]);
    if (!d || dist(d->position, c.fit) > search || dist(d->position, s.position[i]) < 0.25f * s.spacing[i]) continue;
    if (!(d->edge_rays >= 20 && d->edge_rms <= 0.03f * s.radius[i])) continue;
    bool held = false;
    for (int jj : s.wide_neighbours[i]) {
      const auto j = static_cast<size_t>(jj);
      held = held || (s.tracked[j] && dist(s.position[j], d->position) < 0.5f * s.spacing[i]);
    }
    if (held) continue;
    s.position[i] = s.previous[i] = s.field_position[i] = d->position;
    s.score[i] = d->score;
    s.clean[i] = 1;
    s.edge_now[i] = d->edge_radius;
    s.checks[i].check = MarkerCheck::Tracked;
    ++refound;
  }
  return refound;
}

}  // namespace tactile::tracking
