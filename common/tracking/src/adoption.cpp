#include "tactile/tracking/adoption.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

using detail::dist;

void AdoptionOptions::validate() const {
  const auto bad = [](const std::string& what) { throw InvalidInput("adoption options: " + what); };
  if (frames < 0 || frames > 1000) bad("frames " + std::to_string(frames) + " must be 0..1000");
  if (still_frames < 1 || still_frames > 1000) bad("still_frames must be 1..1000");
  if (!(steady_fraction > 0.f && steady_fraction < 2.f)) bad("steady_fraction must be in (0, 2)");
  if (!(site_fraction > 0.f && site_fraction < 1.f)) bad("site_fraction must be in (0, 1)");
  if (!(moving_site_fraction > 0.f && moving_site_fraction <= site_fraction))
    bad("moving_site_fraction must be in (0, site_fraction]");
  if (idle_after < 1) bad("idle_after must be >= 1");
  if (!(gel_margin >= 0.f && gel_margin <= 3.f)) bad("gel_margin must be in [0, 3]");
  if (outside_together < 1) bad("outside_together must be >= 1");
}

void Adoption::reset(const MarkerSet& set, const MarkerModel& model) {
  model_ = model;
  holes_.clear();
  frame_ = 0;
  if (options_.frames > 0) add_holes(set, 0);
}

void Adoption::add_holes(const MarkerSet& set, size_t first_new) {
  const SpacingAt spacing_at = [&](cv::Point2f p) { return model_.spacing_at(p); };
  LatticeOptions lo;
  for (const auto& site : missing_sites(set.reference, spacing_at, model_.image_size, 0.f, lo)) {
    const float s = spacing_at(site);
    // Sites of the markers appended since the last call only (their own missing neighbours); all on a reset.
    bool from_new = first_new == 0;
    int around = 0;
    for (size_t i = 0; i < set.size(); ++i) {
      const float d = dist(set.reference[i], site);
      around += d <= 1.3f * s;
      from_new = from_new || (i >= first_new && d <= 1.3f * s);
    }
    // Beyond the gel region (within gel_margin), only where the whole marker is in the image.
    const bool outside = !model_.gel.contains(site);
    const float r = model_.radius_at(site);
    const bool in_image = site.x >= r && site.y >= r && site.x <= static_cast<float>(model_.image_size.width) - 1.f - r &&
                          site.y <= static_cast<float>(model_.image_size.height) - 1.f - r;
    if (!from_new || (around < 2 && !options_.outer) || !model_.gel.contains(site)) {
      if (!outside || !options_.outer || !in_image || !model_.gel.contains(site, options_.gel_margin * s)) continue;
    }
    bool known = false;
    for (const auto& h : holes_) known = known || dist(h.site, site) < 0.5f * s;
    if (known) continue;
    Hole h;
    h.site = site;
    h.outside = outside;
    h.radius = std::max(1.f, std::round(model_.radius_at(site) * 4.f) / 4.f);
    h.spacing = s;
    std::vector<std::pair<float, int>> d;
    for (size_t i = 0; i < set.size(); ++i) d.emplace_back(dist(set.reference[i], site), static_cast<int>(i));
    const size_t k = std::min<size_t>(6, d.size());
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    for (size_t q = 0; q < k; ++q) h.near.push_back(d[q].second);
    holes_.push_back(std::move(h));
  }
}

void Adoption::adopt(MarkerSet& set, size_t h) {
  Hole& hole = holes_[h];
  std::vector<float> c = hole.contrast;
  set.append(hole.ready_rest, hole.found, hole.radius, detail::median_of(c), set.near, hole.edge);
  holes_.erase(holes_.begin() + static_cast<std::ptrdiff_t>(h));
}

void Adoption::grow_gel(const MarkerSet& set, size_t first_new) {
  if (model_.gel.polygon.size() < 3) return;
  std::vector<cv::Point2f> pts = model_.gel.polygon;
  const float w = static_cast<float>(model_.image_size.width) - 1.f, h = static_cast<float>(model_.image_size.height) - 1.f;
  for (size_t i = first_new; i < set.size(); ++i) {
    const cv::Point2f p = set.reference[i];
    const float m = 0.5f * model_.spacing_at(p);
    for (const cv::Point2f d : {cv::Point2f(m, 0), cv::Point2f(-m, 0), cv::Point2f(0, m), cv::Point2f(0, -m)}) {
      pts.emplace_back(std::clamp(p.x + d.x, 0.f, w), std::clamp(p.y + d.y, 0.f, h));
    }
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  model_.gel.polygon = hull;
}

int Adoption::update(const PaddedFrame& frame, MarkerSet& set, const MarkerDetector& loc) {
  if (options_.frames <= 0 || holes_.empty()) return 0;
  ++frame_;
  std::vector<cv::Point2f> pts, vals;
  const size_t before = set.size();
  for (size_t h = 0; h < holes_.size();) {
    Hole& hole = holes_[h];
    if (hole.misses >= options_.idle_after && frame_ % 4 != 0) {
      ++h;
      continue;
    }
    detail::gather(hole.near, set.tracked, set.reference, set.position, set.reference, pts, vals);
    bool found = false;
    // Only where the gel around the hole is still (its tracked neighbours' median displacement under
    // still_fraction x the radius): on a moving gel the neighbours' fit misplaces the rest estimate.
    bool still = options_.still_fraction <= 0.f;
    if (!still && !vals.empty()) {
      std::vector<float> m;
      for (const auto& v : vals) m.push_back(std::hypot(v.x, v.y));
      still = detail::median_of(m) <= options_.still_fraction * hole.radius;
    }
    if (pts.size() >= 2) {
      cv::Point2f disp;
      detail::affine_at(hole.site, pts, vals, disp);
      const cv::Point2f at = hole.site + disp;
      const float reach = options_.site_fraction * hole.spacing;
      auto d = frame.refine(loc, at, reach, hole.radius);
      if (d) {
        bool held = false;
        for (size_t i = 0; i < set.size() && !held; ++i) {
          held = set.tracked[i] && dist(set.position[i], d->position) < 0.5f * set.spacing[i];
        }
        const cv::Point2f rest = d->position - disp;
        // On a moving gel only a clean disc (moving_ncc): a spot of the scene passing the hole would do otherwise.
        // Only a marker seen clearly: a clean edge circle (a marker merged with a dark spot of the scene, or a spot
        // alone, is no circle of a marker's size), and on a moving gel a high disc correlation (moving_ncc).
        const bool clean = options_.clean_edge_rays <= 0 ||
                           (d->edge_rays >= options_.clean_edge_rays && d->edge_rms <= options_.clean_edge_rms * hole.radius);
        const float allowed = still ? reach : options_.moving_site_fraction * hole.spacing;
        if (!held && clean && dist(rest, hole.site) <= allowed && (still || d->score >= options_.moving_ncc)) {
          found = true;
          hole.still_run = still ? hole.still_run + 1 : 0;
          hole.found = d->position;
          hole.edge = d->edge_rays >= 20 && d->edge_rms <= 0.03f * hole.radius ? d->edge_radius : 0.f;
          hole.rest.push_back(rest);
          hole.contrast.push_back(d->contrast);
        }
      }
    }
    if (!found) {
      hole.ready = false;
      hole.still_run = 0;
      hole.rest.clear();
      hole.contrast.clear();
      ++hole.misses;
      ++h;
      continue;
    }
    hole.misses = 0;
    if (static_cast<int>(hole.rest.size()) > options_.frames) {
      hole.rest.erase(hole.rest.begin());
      hole.contrast.erase(hole.contrast.begin());
    }
    // Steady for `frames` frames; on a still gel for still_frames (there the find is its rest position, and the gel
    // may start to move before `frames` frames pass: a hidden row seen while an object lifts off).
    const int need = hole.still_run >= options_.still_frames ? options_.still_frames : options_.frames;
    const size_t first = hole.rest.size() - std::min(hole.rest.size(), static_cast<size_t>(need));
    cv::Point2f mean(0, 0);
    for (size_t k = first; k < hole.rest.size(); ++k) mean += hole.rest[k];
    mean *= 1.f / static_cast<float>(std::max<size_t>(1, hole.rest.size() - first));
    bool steady = static_cast<int>(hole.rest.size()) >= need;
    for (size_t k = first; k < hole.rest.size(); ++k) {
      steady = steady && dist(hole.rest[k], mean) <= options_.steady_fraction * hole.radius;
    }
    if (!steady) {
      ++h;
      continue;
    }
    hole.ready = true;
    hole.ready_rest = mean;
    if (hole.outside) {  // adopted below, in company
      ++h;
      continue;
    }
    adopt(set, h);
  }
  const auto ready = std::count_if(holes_.begin(), holes_.end(), [](const Hole& x) { return x.ready; });
  if (ready >= options_.outside_together) {
    for (size_t h = 0; h < holes_.size();) {
      if (holes_[h].ready) {
        adopt(set, h);
      } else {
        ++h;
      }
    }
  }
  const size_t added = set.size() - before;
  if (added > 0 && options_.outer) {
    grow_gel(set, before);
    add_holes(set, before);
  }
  return static_cast<int>(added);
}

}  // namespace tactile::tracking
