#include "tactile/tracking/reference.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

using detail::dist;

void ReferenceOptions::validate() const {
  const auto bad = [](const std::string& w) { throw InvalidInput("reference options: " + w); };
  if (frames < 1 || frames > 1000) bad("frames " + std::to_string(frames) + " must be 1..1000");
  if (!(max_relative_motion > 0.f && max_relative_motion < 1.f)) bad("max_relative_motion must be in (0, 1)");
  if (!(moving_relative_motion > 0.f && moving_relative_motion < 1.f)) bad("moving_relative_motion must be in (0, 1)");
  if (!(moving_motion_fraction >= 0.f && moving_motion_fraction <= 10.f)) bad("moving_motion_fraction must be in [0, 10]");
  if (!(min_relative_motion_px >= 0.f && std::isfinite(min_relative_motion_px))) {
    bad("min_relative_motion_px must be >= 0");
  }
  if (!(min_share >= 0.f && min_share <= 1.f)) bad("min_share must be 0..1");
  if (!(min_coverage >= 0.f && min_coverage <= 1.f)) bad("min_coverage must be 0..1");
  if (attempts < 1 || attempts > 100000) bad("attempts " + std::to_string(attempts) + " must be >= 1");
  if (min_markers < 3) bad("min_markers " + std::to_string(min_markers) + " must be >= 3");
  if (!(min_contrast_fraction > 0.f && min_contrast_fraction <= 2.f)) bad("min_contrast_fraction must be in (0, 2]");
  detection.validate();
  lattice.validate();
}

std::string ReferenceQuality::summary() const {
  std::string s = std::to_string(markers) + " of " + std::to_string(expected) + " markers, " +
                  std::to_string(static_cast<int>(std::lround(100.0 * coverage))) + " % of the gel";
  if (poor) s += ", poor";
  return s;
}

float gel_coverage(const std::vector<cv::Point2f>& markers, const MarkerModel& m) {
  if (markers.size() < 3) return 0.f;
  std::vector<cv::Point2f> hull;
  cv::convexHull(markers, hull);
  cv::Point2f c{0, 0};
  for (const auto& p : hull) c += p;
  c *= 1.f / static_cast<float>(hull.size());
  for (auto& p : hull) {
    const cv::Point2f d = p - c;
    const float n = std::max(1e-3f, std::hypot(d.x, d.y));
    p += d * (0.5f * m.spacing_at(p) / n);
  }
  std::vector<cv::Point2f> gel = m.gel.polygon;
  if (gel.size() < 3) {
    const auto w = static_cast<float>(m.image_size.width - 1), h = static_cast<float>(m.image_size.height - 1);
    gel = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  }
  const double area = cv::contourArea(gel);
  if (area <= 0) return 0.f;
  std::vector<cv::Point2f> inter;
  const float a = cv::intersectConvexConvex(hull, gel, inter, true);
  return static_cast<float>(std::clamp(a / area, 0.0, 1.0));
}

ReferenceBuilder::ReferenceBuilder(MarkerModel model, ReferenceOptions options, DetectorOptions localiser)
    : model_(std::move(model)), options_(options), localiser_(localiser) {
  model_.validate();
  options_.validate();
  restart();
}

void ReferenceBuilder::restart() {
  collected_ = 0;
  tracks_.clear();
  found_.clear();
  radius_.clear();
  edge_.clear();
  contrast_.clear();
  misses_.clear();
  status_ = "taking reference";
}

bool ReferenceBuilder::add(const PaddedFrame& frame) {
  if (frame.size != model_.image_size) {
    throw InvalidInput("reference: frame " + std::to_string(frame.size.width) + "x" +
                       std::to_string(frame.size.height) + " is not the model's " +
                       std::to_string(model_.image_size.width) + "x" + std::to_string(model_.image_size.height));
  }
  const SpacingAt spacing_at = [&](cv::Point2f p) { return model_.spacing_at(p); };
  if (collected_ == 0) {
    // Candidates of the first frame: the model's blobs that form the lattice, and its holes searched more loosely.
    // As dark as the tracking requires (a marker over a darker part of the scene keeps less contrast than the
    // calibration saw): the lattice and steadiness tests tell the scene's spots.
    DetectionOptions det = options_.detection;
    if (det.min_contrast <= 0.f) det.min_contrast = std::max(4.f, options_.min_contrast_fraction * model_.min_contrast);
    const auto cand = detect_markers(frame.image(cv::Rect(frame.pad, frame.pad, frame.size.width, frame.size.height)),
                                     model_, localiser_, det);
    std::vector<Candidate> all = cand;
    const std::array<cv::Point2f, 2>* basis = model_.lattice == LatticeKind::Irregular ? nullptr : &model_.basis;
    auto kept = select_on_lattice(all, spacing_at, options_.lattice, basis);
    if (options_.complete && kept.size() >= 4) {
      std::vector<cv::Point2f> markers;
      for (size_t i : kept) markers.push_back(all[i].detection.position);
      DetectorOptions lo = localiser_.options();
      lo.min_ncc = std::max(0.3f, options_.detection.min_ncc - 0.15f);
      lo.min_contrast = std::max(3.f, 0.5f * model_.min_contrast);
      const MarkerDetector relaxed(lo);
      for (const auto& site : missing_sites(markers, spacing_at, model_.image_size, 0.f, options_.lattice)) {
        const float s = spacing_at(site), r = model_.radius_at(site);
        int around = 0;
        for (const auto& m : markers) around += dist(m, site) <= 1.3f * s;
        if (around < 2 || !model_.gel.contains(site)) continue;  // only holes inside the lattice and the gel
        const float reach = options_.lattice.completion_reach * s;
        if (auto d = frame.refine(relaxed, site, reach, r)) {
          Candidate c{*d, r};
          if (dist(d->position, site) <= reach && c.radius() >= 0.6f * r && c.radius() <= 1.6f * r) all.push_back(c);
        }
      }
      kept = select_on_lattice(all, spacing_at, options_.lattice, basis);
    }
    if (static_cast<int>(kept.size()) < options_.min_markers) {
      status_ = "reference: " + std::to_string(kept.size()) + " markers found, need " +
                std::to_string(options_.min_markers);
      ++attempt_;
      return false;  // again on the next frame
    }
    for (size_t i : kept) {
      // The marker's own radius (quantised: the localiser keeps tables per radius), within the model's range, and
      // its position located again with it (the blob was located at its blob scale).
      float r = std::max(1.f, std::round(std::clamp(all[i].radius(), model_.radius_min, model_.radius_max) * 4.f) / 4.f);
      cv::Point2f p = all[i].detection.position;
      bool strict = true;
      float edge = 0.f;
      if (auto d = frame.refine(localiser_, p, 1.f, r)) {
        p = d->position;
        if (d->edge_rays >= 20 && d->edge_rms <= 0.03f * r) edge = d->edge_radius;
        // A marker touched by the scene (its edge not a clean circle) would be located off its centre: left to the
        // adoption, which takes it once it is seen clean.
        if (options_.clean_edge_rays > 0 &&
            !(d->edge_rays >= options_.clean_edge_rays && d->edge_rms <= options_.clean_edge_rms * r)) {
          continue;
        }
      } else {
        strict = false;  // followed from here, not averaged
      }
      tracks_.push_back({p});
      found_.push_back({static_cast<uint8_t>(strict)});
      radius_.push_back(r);
      edge_.push_back(edge);
      contrast_.push_back(all[i].detection.contrast);
      misses_.push_back(0);
    }
  } else {
    const DetectorOptions lo = [&] {
      DetectorOptions o = localiser_.options();
      o.min_contrast = std::max(3.f, 0.5f * model_.min_contrast);
      return o;
    }();
    const MarkerDetector loc(lo);
    int missed = 0;
    for (size_t i = 0; i < tracks_.size(); ++i) {
      const cv::Point2f last = tracks_[i].back();
      const float search = std::max(1.f, 0.25f * spacing_at(last));
      auto d = frame.refine(loc, last, search, radius_[i]);
      bool strict = d.has_value();
      if (!d) d = frame.refine(loc, last, search, radius_[i], true);  // the relaxed tests keep it followed
      if (d && dist(d->position, last) <= search) {
        tracks_[i].push_back(d->position);
        found_[i].push_back(strict);
      } else {
        tracks_[i].push_back(last);
        found_[i].push_back(0);
        ++misses_[i];
        ++missed;
      }
    }
    // A third of the candidates lost in one frame: the view changed at once (an object pressed in, the sensor
    // knocked). The reference starts again from this frame rather than from the state before it.
    if (3 * missed > static_cast<int>(tracks_.size())) {
      restart();
      status_ = "taking reference (the markers moved at once: starting again)";
      return add(frame);
    }
  }
  ++collected_;
  status_ = "taking reference (frame " + std::to_string(collected_) + " of " + std::to_string(options_.frames) + ", " +
            std::to_string(tracks_.size()) + " candidates)";
  if (collected_ < options_.frames) return false;
  return finish();
}

bool ReferenceBuilder::finish() {
  const size_t n = tracks_.size();
  const size_t frames = tracks_.front().size();
  // Steadiness against the neighbours: in each frame, each candidate's displacement since the first against the
  // affine fit of its nearest candidates' displacements.
  std::vector<uint8_t> keep(n, 1);
  for (size_t i = 0; i < n; ++i) {
    if (misses_[i] * 3 > static_cast<int>(frames)) keep[i] = 0;  // missed in more than a third
  }
  if (frames > 1) {
    std::vector<std::vector<int>> near(n);
    for (size_t i = 0; i < n; ++i) {
      std::vector<std::pair<float, int>> d;
      for (size_t j = 0; j < n; ++j) {
        if (j != i) d.emplace_back(dist(tracks_[i][0], tracks_[j][0]), static_cast<int>(j));
      }
      const size_t k = std::min<size_t>(8, d.size());
      std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
      for (size_t q = 0; q < k; ++q) near[i].push_back(d[q].second);
    }
    std::vector<cv::Point2f> pts, vals;
    for (size_t i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      float worst = 0.f, moved = 0.f;
      for (size_t f = 1; f < frames; ++f) {
        pts.clear();
        vals.clear();
        for (int j : near[i]) {
          const auto uj = static_cast<size_t>(j);
          pts.push_back(tracks_[uj][0]);
          vals.push_back(tracks_[uj][f] - tracks_[uj][0]);
        }
        cv::Point2f fit(0, 0);
        if (!pts.empty()) detail::affine_at(tracks_[i][0], pts, vals, fit);
        worst = std::max(worst, dist(tracks_[i][f] - tracks_[i][0], fit));
        moved = std::max(moved, std::hypot(fit.x, fit.y));
      }
      // Where the gel around it stands, a marker keeps to its neighbours within localisation noise; where a press is
      // going on the field is not affine over a few spacings, and markers depart from their neighbours' fit by more.
      const float s = model_.spacing_at(tracks_[i][0]);
      float limit = std::max(options_.min_relative_motion_px, options_.max_relative_motion * s);
      if (moved > options_.min_relative_motion_px)
        limit = std::max(limit, std::min(options_.moving_motion_fraction * moved, options_.moving_relative_motion * s));
      if (worst > limit) keep[i] = 0;
    }
  }
  // The kept candidates' median motion since the first frame, per frame: averaging a moving gel's frames would blur
  // the reference, so each is taken back by it (and forward to the last frame, which the tracking continues from).
  std::vector<cv::Point2f> motion(frames, cv::Point2f(0, 0));
  for (size_t f = 1; f < frames; ++f) {
    std::vector<float> xs, ys;
    for (size_t i = 0; i < n; ++i) {
      if (keep[i] && found_[i][f]) xs.push_back(tracks_[i][f].x - tracks_[i][0].x), ys.push_back(tracks_[i][f].y - tracks_[i][0].y);
    }
    if (!xs.empty()) motion[f] = {detail::median_of(xs), detail::median_of(ys)};
  }
  Reference r;
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    // The rest position: the mean of the strict finds, each moved back by its neighbours' motion since the first
    // frame (mean_motion: none on a still gel); the current position: the last frame's.
    cv::Point2f sum(0, 0);
    int k = 0;
    for (size_t f = 0; f < frames; ++f) {
      if (!found_[i][f]) continue;
      sum += tracks_[i][f] - motion[f] + motion.back();
      ++k;
    }
    cv::Point2f rest = k > 0 ? sum * (1.f / static_cast<float>(k)) : tracks_[i].back();
    // A marker that moved otherwise than the common motion (a press going on under it): its last position (an
    // average over a moving patch would be neither where it was nor where it is).
    if (dist(rest, tracks_[i].back()) > 0.3f) rest = tracks_[i].back();
    r.positions.push_back(rest);
    r.current.push_back(tracks_[i].back());
    r.radius.push_back(radius_[i]);
    r.contrast.push_back(contrast_[i]);
    r.edge_radius.push_back(edge_[i]);
  }
  ++attempt_;
  r.quality.markers = static_cast<int>(r.positions.size());
  r.quality.expected = static_cast<int>(model_.markers());
  r.quality.coverage = gel_coverage(r.positions, model_);
  r.quality.attempts = attempt_;
  const bool few = r.quality.expected > 0 &&
                   static_cast<float>(r.quality.markers) < options_.min_share * static_cast<float>(r.quality.expected);
  r.quality.poor = few || r.quality.coverage < options_.min_coverage;
  // Taken again only when it is far below the marks (half of them): a reference a little short is completed by the
  // adoption, and every retry delays the first field and risks a reference taken under contact.
  const bool retry = (r.quality.expected > 0 && static_cast<float>(r.quality.markers) <
                                                    0.5f * options_.min_share * static_cast<float>(r.quality.expected)) ||
                     r.quality.coverage < 0.5f * options_.min_coverage;
  restart();
  if (r.quality.markers < options_.min_markers) {
    status_ = "reference: " + std::to_string(r.quality.markers) + " steady markers, need " +
              std::to_string(options_.min_markers);
    return false;
  }
  if (retry && attempt_ < options_.attempts) {
    status_ = "reference poor (" + r.quality.summary() + "): retrying, attempt " + std::to_string(attempt_ + 1) +
              " of " + std::to_string(options_.attempts);
    return false;
  }
  // Good, or poor after every attempt: used (flagged poor). The latest attempt, whose positions are this frame's.
  result_ = std::move(r);
  attempt_ = 0;
  return true;
}

}  // namespace tactile::tracking
