#include "tactile/tracking/wide_search.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

using detail::dist;

void WideSearchOptions::validate() const {
  const auto bad = [](const std::string& what) { throw InvalidInput("wide search options: " + what); };
  if (frames < 0 || frames > 100) bad("frames must be 0..100");
  if (!(reach_fraction > 0.f && reach_fraction < 3.f)) bad("reach_fraction must be in (0, 3)");
  if (!(min_ncc > 0.f && min_ncc <= 1.f)) bad("min_ncc must be in (0, 1]");
  if (!(spread_factor > 0.f && std::isfinite(spread_factor))) bad("spread_factor must be > 0");
  if (!(moved_fraction >= 0.f && std::isfinite(moved_fraction))) bad("moved_fraction must be >= 0");
}

namespace {
// Marker i at least half a spacing inside the box of its wide neighbours' reference positions.
bool surrounded(const MarkerSet& s, size_t i) {
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (int j : s.wide_neighbours[i]) {
    const cv::Point2f& p = s.reference[static_cast<size_t>(j)];
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const cv::Point2f c = s.reference[i];
  const float m = 0.5f * s.spacing[i];
  return c.x >= x0 + m && c.x <= x1 - m && c.y >= y0 + m && c.y <= y1 - m;
}

bool held(const MarkerSet& s, size_t i, cv::Point2f p) {
  for (int j : s.wide_neighbours[i]) {
    const auto uj = static_cast<size_t>(j);
    if (s.tracked[uj] && dist(s.position[uj], p) < 0.5f * s.spacing[i]) return true;
  }
  return false;
}
}  // namespace

int WideSearch::update(const PaddedFrame& frame, MarkerSet& s, const MarkerDetector& loc) {
  if (options_.frames <= 0) return 0;
  const size_t n = s.size();
  leads_.resize(n);
  std::vector<float> moved, resid;
  int taken = 0;
  for (size_t i = 0; i < n; ++i) {
    Lead& lead = leads_[i];
    if (s.tracked[i]) {
      lead.hits = 0;
      continue;
    }
    moved.clear();
    resid.clear();
    bool all = true;
    for (int jj : s.neighbours[i]) {
      const auto j = static_cast<size_t>(jj);
      all = all && s.tracked[j];
      moved.push_back(dist(s.position[j], s.reference[j]));
      resid.push_back(s.checks[j].residual);
    }
    if (!all || moved.size() < 3 || detail::median_of(moved) < options_.moved_fraction * s.radius[i] ||
        !surrounded(s, i)) {
      lead.hits = 0;
      continue;
    }
    const float floor = 0.07f * s.radius[i];
    const float limit = std::min(options_.reach_fraction * s.spacing[i],
                                 std::max(floor, options_.spread_factor * detail::median_of(resid)));
    const cv::Point2f fit = s.position[i];  // filled from the neighbours, or placed at their fit by the check
    const float search = std::max(1.f, 0.3f * s.spacing[i]);
    const auto good = [&](const std::optional<Detection>& d) {
      return d && d->score >= options_.min_ncc && dist(d->position, fit) <= limit && !held(s, i, d->position);
    };
    bool found = false;
    if (lead.hits > 0) {
      const cv::Point2f expect = fit + lead.offset;
      const auto d = frame.refine(loc, expect, search, s.radius[i]);
      if (good(d) && dist(d->position, expect) < 0.1f * s.spacing[i]) {
        lead = {lead.hits + 1, d->position, lead.at, d->position - fit, d->score};
        found = true;
      } else {
        lead.hits = 0;
      }
    }
    if (!found) {
      std::optional<Detection> only;
      int blobs = 0;
      for (int k = 0; k < 9 && blobs < 2; ++k) {
        const float a = static_cast<float>(k) * std::numbers::pi_v<float> / 4.f;
        const cv::Point2f start =
            k == 8 ? fit : fit + 0.45f * s.spacing[i] * cv::Point2f(std::cos(a), std::sin(a));
        auto d = frame.refine(loc, start, search, s.radius[i]);
        if (!good(d) || (only && dist(only->position, d->position) < 0.25f * s.spacing[i])) continue;
        only = d;
        ++blobs;
      }
      if (blobs != 1) continue;
      lead = {1, only->position, only->position, only->position - fit, only->score};
    }
    if (lead.hits < options_.frames) continue;
    s.position[i] = lead.at;
    s.previous[i] = lead.before;
    s.field_position[i] = lead.at;
    s.score[i] = lead.score;
    s.tracked[i] = 1;
    s.checks[i].check = MarkerCheck::Tracked;
    lead.hits = 0;
    ++taken;
  }
  return taken;
}

}  // namespace tactile::tracking
