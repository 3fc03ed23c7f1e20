#include "tactile/tracking/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
float dist(cv::Point2f a, cv::Point2f b) { return std::hypot(a.x - b.x, a.y - b.y); }

float quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0.f;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<size_t>(k)];
}

// A blob seen at one place over the analysed frames.
struct Track {
  cv::Point2f sum{0, 0}, first{0, 0}, last{0, 0};
  int hits = 0;
  int last_frame = -1;
  std::vector<float> radius, contrast, score, quality;
  bool completed = false;
  cv::Point2f mean() const { return sum * (1.f / static_cast<float>(std::max(1, hits))); }
};

// A blob joins the track whose last position lies within `reach` px: a marker moves little from one analysed frame to
// the next (a gripper closing on it: a px or two), a spot of a scene moving behind a clear gel moves on.
void add_to_tracks(std::vector<Track>& tracks, const Candidate& c, int frame, float reach) {
  const cv::Point2f p = c.detection.position;
  Track* best = nullptr;
  float bd = std::clamp(0.6f * c.scale, 1.5f, reach);
  for (auto& t : tracks) {
    if (t.last_frame == frame) continue;
    const float d = dist(t.last, p);
    if (d < bd) bd = d, best = &t;
  }
  if (!best) {
    best = &tracks.emplace_back();
    best->first = p;
  }
  best->last = p;
  best->sum += p;
  ++best->hits;
  best->last_frame = frame;
  best->radius.push_back(c.radius());
  best->contrast.push_back(c.detection.contrast);
  best->score.push_back(c.detection.score);
  best->quality.push_back(c.quality());
}

Candidate as_candidate(const Track& t) {
  Candidate c;
  c.detection.position = t.mean();
  c.detection.contrast = quantile(t.contrast, 0.5);
  c.detection.score = quantile(t.score, 0.5);
  c.scale = quantile(t.radius, 0.5);
  return c;
}

// The radius most candidates share: the mode of log radius, weighted by quality, over bins of 10 %.
float radius_mode(const std::vector<Candidate>& c) {
  constexpr float kBin = 0.1f;
  std::vector<double> hist(80, 0.0);
  for (const auto& k : c) {
    const int b = static_cast<int>(std::floor(std::log(std::max(1.f, k.scale)) / kBin));
    if (b >= 0 && b < static_cast<int>(hist.size())) hist[static_cast<size_t>(b)] += k.quality();
  }
  size_t best = 0;
  double bv = -1;
  for (size_t b = 0; b < hist.size(); ++b) {
    const double v = hist[b] + 0.5 * ((b > 0 ? hist[b - 1] : 0) + (b + 1 < hist.size() ? hist[b + 1] : 0));
    if (v > bv) bv = v, best = b;
  }
  // The weighted median of the candidates within a bin of the mode.
  std::vector<std::pair<float, float>> near;
  for (const auto& k : c) {
    const float b = std::log(std::max(1.f, k.scale)) / kBin;
    if (std::abs(b - (static_cast<float>(best) + 0.5f)) <= 1.5f) near.emplace_back(k.scale, k.quality());
  }
  if (near.empty()) return std::exp((static_cast<float>(best) + 0.5f) * kBin);
  std::sort(near.begin(), near.end());
  double total = 0, acc = 0;
  for (const auto& n : near) total += n.second;
  for (const auto& n : near) {
    acc += n.second;
    if (acc >= total / 2) return n.first;
  }
  return near.back().first;
}

// The lattice step of candidates (lattice_step weighted by quality); without symmetric pairs (a few markers), the
// median nearest-neighbour distance.
float spacing_of(const std::vector<Candidate>& c) {
  std::vector<cv::Point2f> p;
  std::vector<float> w;
  for (const auto& k : c) p.push_back(k.detection.position), w.push_back(k.quality());
  const float s = lattice_step(p, w);
  return s > 0.f ? s : median_spacing(p);
}

struct Selection {
  std::vector<Candidate> markers;
  std::vector<uint8_t> completed;
  CalibrationTry info;
  float r0 = 0.f, s0 = 0.f;
  QuadraticField field;
};

Selection select_markers(const std::vector<cv::Mat>& images, Polarity pol, const CalibrationOptions& o) {
  Selection out;
  out.info.polarity = pol;
  const cv::Size size = images.front().size();
  const float rmin = o.min_radius > 0.f ? o.min_radius : 1.5f * std::max(1.f, static_cast<float>(size.width) / 640.f);
  const float rmax = o.max_radius > 0.f ? o.max_radius : static_cast<float>(std::min(size.width, size.height)) / 12.f;
  const MarkerDetector loc(o.localiser);
  const float reach = 3.f * std::max(1.f, static_cast<float>(size.width) / 320.f);
  std::vector<Track> tracks;
  for (size_t f = 0; f < images.size(); ++f) {
    const auto blobs = find_blobs(images[f], rmin, std::max(rmin, rmax), loc, o.detection);
    out.info.blobs += static_cast<int>(blobs.size());
    for (const auto& b : blobs) add_to_tracks(tracks, b, static_cast<int>(f), reach);
  }
  const int need = std::max(1, static_cast<int>(std::ceil(o.min_support * static_cast<float>(images.size()) - 1e-3f)));
  // Supported tracks whose motion over the frames agrees with their neighbours' (the median of the 6 nearest): a
  // spot of a scene sliding behind the gel moves on its own, markers move with the gel around them.
  std::vector<const Track*> kept_tracks;
  for (const auto& t : tracks) {
    if (t.hits >= need) kept_tracks.push_back(&t);
  }
  std::vector<Candidate> cand;
  const float own = 2.f * std::max(1.f, static_cast<float>(size.width) / 320.f);
  for (const Track* t : kept_tracks) {
    const cv::Point2f moved = t->last - t->first;
    std::vector<std::pair<float, const Track*>> near;
    for (const Track* u : kept_tracks) {
      if (u != t) near.emplace_back(dist(u->first, t->first), u);
    }
    const size_t k = std::min<size_t>(6, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end(),
                      [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<float> xs, ys;
    for (size_t q = 0; q < k; ++q) {
      const cv::Point2f m = near[q].second->last - near[q].second->first;
      xs.push_back(m.x), ys.push_back(m.y);
    }
    const cv::Point2f typical = k ? cv::Point2f(quantile(xs, 0.5), quantile(ys, 0.5)) : cv::Point2f(0, 0);
    if (dist(moved, typical) <= own) cand.push_back(as_candidate(*t));
  }
  out.info.candidates = static_cast<int>(cand.size());
  if (cand.size() < static_cast<size_t>(std::max(2, o.min_markers))) return out;

  // First pass: one radius and one spacing for the whole image, from the most marker-like candidates (a cluttered
  // scene gives many weak ones; the markers' disc correlation and contrast stand out).
  std::vector<Candidate> best;
  {
    std::vector<float> q;
    for (const auto& c : cand) q.push_back(c.quality());
    const float q90 = quantile(q, 0.9);
    for (const auto& c : cand) {
      if (c.quality() >= 0.4f * q90) best.push_back(c);
    }
  }
  const float r0 = radius_mode(best);
  std::vector<Candidate> sized;
  for (const auto& c : cand) {
    if (c.scale >= 0.5f * r0 && c.scale <= 1.7f * r0) sized.push_back(c);
  }
  float s0 = spacing_of(sized);
  if (!(s0 > 2.f * r0)) s0 = 4.f * r0;
  auto kept = select_on_lattice(sized, [&](cv::Point2f) { return s0; }, o.lattice);
  // Second pass: the radius over the image (perspective), the spacing scaled with it.
  std::vector<cv::Point2f> pts;
  std::vector<float> radii;
  for (size_t i : kept) pts.push_back(sized[i].detection.position), radii.push_back(sized[i].scale);
  QuadraticField field = QuadraticField::fit(pts, radii, size);
  const float r_lo = 0.5f * quantile(radii, 0.05), r_hi = 1.6f * quantile(radii, 0.95);
  const auto r_at = [&](cv::Point2f p) { return std::clamp(field.at(p, size), r_lo, r_hi); };
  const float r_med = quantile(radii, 0.5);
  {
    std::vector<Candidate> first;
    for (size_t i : kept) first.push_back(sized[i]);
    const float s1 = spacing_of(first);
    if (s1 > 2.f * r_med) s0 = s1;
  }
  const SpacingAt spacing_at = [&](cv::Point2f p) { return s0 * r_at(p) / std::max(1e-3f, r_med); };
  std::vector<Candidate> local;
  for (const auto& c : cand) {
    const float e = r_at(c.detection.position);
    if (c.scale >= 0.6f * e && c.scale <= 1.6f * e) local.push_back(c);
  }
  kept = select_on_lattice(local, spacing_at, o.lattice);
  std::vector<uint8_t> completed(local.size(), 0);

  // Completion: missing neighbours searched with looser tests on every frame (markers over a dark part of the scene);
  // found in enough frames, a candidate.
  {
    std::vector<cv::Point2f> markers;
    for (size_t i : kept) markers.push_back(local[i].detection.position);
    DetectorOptions lo = o.localiser;
    lo.min_ncc = std::max(0.3f, o.detection.min_ncc - 0.15f);
    lo.min_contrast = 5.f;
    const MarkerDetector relaxed(lo);
    std::vector<PaddedFrame> frames;
    for (const auto& img : images) frames.emplace_back(img, r_hi);
    for (const auto& site : missing_sites(markers, spacing_at, size, 0.f, o.lattice)) {
      const float r = r_at(site), reach_px = o.lattice.completion_reach * spacing_at(site);
      // Only holes inside the lattice (two markers or more within 1.3 spacings; a site beyond its edge has one): the
      // looser tests would take spots of the scene beyond it.
      int around = 0;
      for (const auto& m : markers) around += dist(m, site) <= 1.3f * spacing_at(site);
      if (around < 2) continue;
      std::vector<Track> found;
      for (size_t f = 0; f < images.size(); ++f) {
        if (auto d = frames[f].refine(relaxed, site, reach_px, r)) {
          if (dist(d->position, site) > reach_px) continue;
          Candidate c{*d, r};
          if (c.radius() < 0.6f * r || c.radius() > 1.6f * r) continue;
          add_to_tracks(found, c, static_cast<int>(f), reach_px);
        }
      }
      for (const auto& t : found) {
        if (t.hits >= need) {
          Candidate c = as_candidate(t);
          c.scale = r;
          local.push_back(c);
          completed.push_back(1);
        }
      }
    }
    kept = select_on_lattice(local, spacing_at, o.lattice);
  }
  std::sort(kept.begin(), kept.end(), [&](size_t a, size_t b) {
    const auto& p = local[a].detection.position;
    const auto& q = local[b].detection.position;
    return p.y != q.y ? p.y < q.y : p.x < q.x;
  });
  double quality = 0;
  for (size_t i : kept) {
    out.markers.push_back(local[i]);
    out.completed.push_back(completed[i]);
    out.info.completed += completed[i];
    quality += local[i].quality();
  }
  out.info.markers = static_cast<int>(kept.size());
  std::vector<cv::Point2f> sites;
  for (const auto& m : out.markers) sites.push_back(m.detection.position);
  out.info.order = measure_lattice(sites).order;
  out.info.score = static_cast<float>(quality);
  out.r0 = r_med;
  out.s0 = s0;
  out.field = field;
  return out;
}

// The markers' convex hull, each vertex moved half a local spacing away from the hull's centre (onto the image's border
// where the markers reach within a spacing of it), inside the image.
GelRegion gel_of(const std::vector<cv::Point2f>& sites, const MarkerModel& m) {
  GelRegion g;
  if (sites.size() < 3) return g;
  std::vector<cv::Point2f> hull;
  cv::convexHull(sites, hull);
  cv::Point2f c{0, 0};
  for (const auto& p : hull) c += p;
  c *= 1.f / static_cast<float>(hull.size());
  const float w = static_cast<float>(m.image_size.width) - 1.f, h = static_cast<float>(m.image_size.height) - 1.f;
  for (const auto& p : hull) {
    const cv::Point2f d = p - c;
    const float n = std::max(1e-3f, std::hypot(d.x, d.y));
    const float s = m.spacing_at(p);
    cv::Point2f q = p + d * (0.5f * s / n);
    // Markers within a spacing of the image's border: the gel runs on past it (a GelSight's grid fills the view, the
    // markers cut by the border are the gel's too).
    if (p.x < s) q.x = 0.f;
    if (p.y < s) q.y = 0.f;
    if (p.x > w - s) q.x = w;
    if (p.y > h - s) q.y = h;
    g.polygon.emplace_back(std::clamp(q.x, 0.f, w), std::clamp(q.y, 0.f, h));
  }
  std::vector<cv::Point2f> convex;
  cv::convexHull(g.polygon, convex);
  g.polygon = convex;
  return g;
}

}  // namespace

void CalibrationOptions::validate() const {
  const auto bad = [](const std::string& w) { throw InvalidInput("calibration options: " + w); };
  if (max_frames < 1 || max_frames > 1000) bad("max_frames " + std::to_string(max_frames) + " must be 1..1000");
  if (!std::isfinite(min_radius) || !std::isfinite(max_radius)) bad("radius range is not finite");
  if (min_radius > 0.f && max_radius > 0.f && max_radius < min_radius) bad("max_radius is below min_radius");
  if (!(min_support > 0.f && min_support <= 1.f)) bad("min_support must be in (0, 1]");
  if (min_markers < 3) bad("min_markers " + std::to_string(min_markers) + " must be >= 3");
  detection.validate();
  lattice.validate();
}

Calibration calibrate(std::span<const cv::Mat> frames, const CalibrationOptions& o) {
  o.validate();
  if (frames.empty()) throw InvalidInput("calibrate: no frames");
  std::vector<cv::Mat> grey;
  const size_t n = std::min(frames.size(), static_cast<size_t>(o.max_frames));
  for (size_t k = 0; k < n; ++k) {
    const size_t i = n == 1 ? 0 : k * (frames.size() - 1) / (n - 1);
    grey.push_back(to_grey(frames[i]));
    if (grey.back().size() != grey.front().size()) {
      throw InvalidInput("calibrate: frame " + std::to_string(i) + " is " + std::to_string(grey.back().cols) + "x" +
                         std::to_string(grey.back().rows) + ", the first " + std::to_string(grey.front().cols) + "x" +
                         std::to_string(grey.front().rows));
    }
  }
  const cv::Size size = grey.front().size();
  if (size.width < 16 || size.height < 16) {
    throw InvalidInput("calibrate: frames of " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                       " are too small");
  }
  Calibration out;
  out.frames = static_cast<int>(grey.size());
  std::vector<Polarity> pols;
  if (o.polarity) {
    pols.push_back(*o.polarity);
  } else {
    pols = {Polarity::Dark, Polarity::Bright};
  }
  Selection best;
  bool have = false;
  for (Polarity pol : pols) {
    std::vector<cv::Mat> imgs;
    for (const auto& g : grey) imgs.push_back(marker_image(g, pol));
    Selection s = select_markers(imgs, pol, o);
    out.tries.push_back(s.info);
    if (!have || s.info.score > best.info.score) best = std::move(s), have = true;
  }
  if (static_cast<int>(best.markers.size()) < o.min_markers) {
    std::string seen;
    for (const auto& t : out.tries) {
      seen += (seen.empty() ? "" : "; ") + std::string(polarity_name(t.polarity)) + ": " + std::to_string(t.blobs) +
              " blobs, " + std::to_string(t.candidates) + " steady, " + std::to_string(t.markers) + " on a lattice";
    }
    throw InvalidInput("calibrate: found " + std::to_string(best.markers.size()) + " markers, need at least " +
                       std::to_string(o.min_markers) + " (" + seen + ")");
  }
  MarkerModel& m = out.model;
  m.image_size = size;
  m.polarity = best.info.polarity;
  std::vector<float> radii, contrasts;
  for (const auto& c : best.markers) {
    m.sites.push_back(c.detection.position);
    radii.push_back(c.scale);
    contrasts.push_back(c.detection.contrast);
  }
  out.radii = radii;
  out.contrasts = contrasts;
  out.completed = best.completed;
  m.radius = quantile(radii, 0.5);
  m.radius_min = std::min(m.radius, 0.85f * quantile(radii, 0.05));
  m.radius_max = std::max(m.radius, 1.15f * quantile(radii, 0.95));
  m.radius_field = QuadraticField::fit(m.sites, radii, size);
  const LatticeShape shape = measure_lattice(m.sites);
  m.lattice = shape.kind;
  m.basis = shape.basis;
  m.spacing = std::max(best.s0, 2.f * m.radius);  // the lattice step at the median radius (spacing_at scales it)
  m.contrast = quantile(contrasts, 0.5);
  m.min_contrast = std::max(5.f, std::min(0.5f * quantile(contrasts, 0.1), 0.3f * m.contrast));
  m.contrast = std::max(m.contrast, m.min_contrast);
  m.gel = gel_of(m.sites, m);
  // Lighting: the gel just around the markers (1.6..2.4 radii), on the first analysed frame.
  {
    const cv::Mat& g = grey.front();
    std::vector<float> ring;
    for (size_t i = 0; i < m.sites.size(); ++i) {
      const cv::Point2f p = m.sites[i];
      const float r = radii[i];
      const int h = static_cast<int>(std::ceil(2.4f * r));
      for (int y = -h; y <= h; ++y) {
        for (int x = -h; x <= h; ++x) {
          const float d = std::hypot(static_cast<float>(x), static_cast<float>(y));
          const int px = static_cast<int>(std::lround(p.x)) + x, py = static_cast<int>(std::lround(p.y)) + y;
          if (d < 1.6f * r || d > 2.4f * r || px < 0 || py < 0 || px >= g.cols || py >= g.rows) continue;
          ring.push_back(g.at<uint8_t>(py, px));
        }
      }
    }
    m.background = quantile(ring, 0.5);
    for (auto& v : ring) v = std::abs(v - m.background);
    m.background_spread = quantile(ring, 0.5);
  }
  const MarkerDetector loc(o.localiser);
  const float blur = loc.estimate_blur(marker_image(grey.front(), m.polarity), m.sites, m.radius);
  m.blur_sigma = blur > 0.f ? blur : 0.f;
  m.validate();
  return out;
}

cv::Mat draw_calibration(const cv::Mat& frame, const Calibration& cal) {
  cv::Mat out;
  cv::Mat g = to_grey(frame);
  if (g.cols < 480) cv::resize(g, g, {}, 2.0, 2.0, cv::INTER_CUBIC);  // small frames drawn twice the size
  cv::cvtColor(g, out, cv::COLOR_GRAY2BGR);
  const auto& m = cal.model;
  const float s = static_cast<float>(g.cols) / static_cast<float>(m.image_size.width);
  if (m.gel.polygon.size() >= 3) {
    std::vector<cv::Point> poly;
    for (const auto& p : m.gel.polygon) poly.emplace_back(cvRound(p.x * s), cvRound(p.y * s));
    cv::polylines(out, poly, true, cv::Scalar(255, 120, 0), 1, cv::LINE_AA);
  }
  for (size_t i = 0; i < m.sites.size(); ++i) {
    const float r = i < cal.radii.size() ? cal.radii[i] : m.radius;
    const bool completed = i < cal.completed.size() && cal.completed[i];
    cv::circle(out, cv::Point(cvRound(m.sites[i].x * s), cvRound(m.sites[i].y * s)), std::max(2, cvRound(r * s)),
               completed ? cv::Scalar(0, 220, 255) : cv::Scalar(0, 220, 0), 1, cv::LINE_AA);
  }
  const std::string text = describe(m);
  cv::putText(out, text, {4, out.rows - 6}, cv::FONT_HERSHEY_PLAIN, out.cols >= 600 ? 0.9 : 0.6,
              cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, text, {4, out.rows - 6}, cv::FONT_HERSHEY_PLAIN, out.cols >= 600 ? 0.9 : 0.6,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

}  // namespace tactile::tracking
