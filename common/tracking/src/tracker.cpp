#include "tactile/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "small_solve.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
float dist(cv::Point2f a, cv::Point2f b) { return std::hypot(a.x - b.x, a.y - b.y); }
// The radial edges' circle (Detection::edge_*; 24 rays): a clean edge (the marker's own, for its measured radius and
// trusted_edge_radius) has at least kCleanEdgeRays agreeing rays and an RMS of at most kCleanEdgeRms radii; a lost
// marker re-acquired by the relaxed tests needs kReacquireEdgeRays (and relaxed_edge_rms).
constexpr int kCleanEdgeRays = 20;
constexpr float kCleanEdgeRms = 0.03f;
constexpr int kReacquireEdgeRays = 16;

float median_of(std::vector<float>& v) {
  if (v.empty()) return 0.f;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}

cv::Point2f median_point(std::vector<float>& xs, std::vector<float>& ys) { return {median_of(xs), median_of(ys)}; }

cv::Point2f mean_of(const std::vector<cv::Point2f>& v) {
  cv::Point2f sum{0, 0};
  for (const auto& e : v) sum += e;
  return v.empty() ? sum : sum * (1.f / static_cast<float>(v.size()));
}

// Every point within tol of c (a run of rest estimates steady about their mean).
bool all_within(const std::vector<cv::Point2f>& v, cv::Point2f c, float tol) {
  return std::all_of(v.begin(), v.end(), [&](const cv::Point2f& e) { return std::hypot(e.x - c.x, e.y - c.y) <= tol; });
}

// Median nearest-neighbour distance of a point set (O(n^2), n is a few hundred at most).
float median_spacing(const std::vector<cv::Point2f>& p) {
  std::vector<float> nn;
  for (size_t i = 0; i < p.size(); ++i) {
    float best = 1e30f;
    for (size_t j = 0; j < p.size(); ++j) {
      if (i != j) best = std::min(best, dist(p[i], p[j]));
    }
    if (best < 1e30f) nn.push_back(best);
  }
  return median_of(nn);
}
// Least-squares affine fit u(p) = a + B (p - centre) of vectors u_j given at points p_j; returns a (the fit
// at centre). Fewer than 3 points or a degenerate (collinear) set: the mean. false if no point.
bool affine_at(cv::Point2f centre, std::span<const cv::Point2f> pts, std::span<const cv::Point2f> vals,
               cv::Point2f& out) {
  const size_t n = pts.size();
  if (n == 0) return false;
  double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  double su[2] = {0, 0}, sxu[2] = {0, 0}, syu[2] = {0, 0};
  for (size_t k = 0; k < n; ++k) {
    const double x = pts[k].x - centre.x, y = pts[k].y - centre.y;
    const double u[2] = {vals[k].x, vals[k].y};
    s1 += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    for (int c = 0; c < 2; ++c) {
      su[c] += u[c];
      sxu[c] += x * u[c];
      syu[c] += y * u[c];
    }
  }
  const double det = s1 * (sxx * syy - sxy * sxy) - sx * (sx * syy - sxy * sy) + sy * (sx * sxy - sxx * sy);
  // Relative conditioning: det scales with n^3 d^4.
  const double scale = (sxx + syy) / s1;
  double a[2];
  for (int c = 0; c < 2; ++c) {
    if (n < 3 || std::abs(det) < 1e-3 * s1 * s1 * s1 * scale * scale) {
      a[c] = su[c] / s1;
    } else {
      a[c] =
          (su[c] * (sxx * syy - sxy * sxy) - sx * (sxu[c] * syy - sxy * syu[c]) + sy * (sxu[c] * sxy - sxx * syu[c])) /
          det;
    }
  }
  out = {static_cast<float>(a[0]), static_cast<float>(a[1])};
  return true;
}
// Like affine_at, with a quadratic model when there are at least 9 points (the gel's deformation around a
// contact, a twist core and its decay, is smooth but not affine over two marker spacings). scale: the
// coordinates' typical size (the spacing), for conditioning.
constexpr double kMaxQuadraticGain = 10.0;
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
bool local_fit_at(cv::Point2f centre, std::span<const cv::Point2f> pts, std::span<const cv::Point2f> vals, float scale,
                  cv::Point2f& out) {
  if (pts.size() < 9) return affine_at(centre, pts, vals, out);
  // Only where the points surround the centre: a quadratic extrapolates wildly (markers at the border).
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const float m = 0.5f * scale;
  if (centre.x < x0 + m || centre.x > x1 - m || centre.y < y0 + m || centre.y > y1 - m)
    return affine_at(centre, pts, vals, out);
  // Normal equations of the quadratic 1, x, y, x^2, xy, y^2 (coordinates over the scale), both components.
  double ata[6][6] = {}, atb[6][2] = {};
  const double inv = 1.0 / std::max(1e-3f, scale);
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = (pts[k].x - centre.x) * inv, y = (pts[k].y - centre.y) * inv;
    const double a[6] = {1, x, y, x * x, x * y, y * y};
    const double u = vals[k].x, v = vals[k].y;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c <= r; ++c) ata[r][c] += a[r] * a[c];
      atb[r][0] += a[r] * u;
      atb[r][1] += a[r] * v;
    }
  }
  for (int r = 0; r < 6; ++r)
    for (int c = r + 1; c < 6; ++c) ata[r][c] = ata[c][r];
  detail::Cholesky<6> chol;
  if (!chol.factor(ata) || chol.rcond_1(ata) < 1e-6) return affine_at(centre, pts, vals, out);
  double cu[6], cv[6];
  for (int r = 0; r < 6; ++r) {
    cu[r] = atb[r][0];
    cv[r] = atb[r][1];
  }
  // Determined by the points only if its value at the centre does not amplify their noise: the variance gain
  // e0' (A'A)^-1 e0 is 0.3..1 for neighbours around a marker of the lattice (up to 3 seen; above 10 the affine fit
  // is used), but hundreds when they lie in two columns or rows with the marker's own one missing (its column of
  // markers untracked beside a thin edge pressed into the gel): x^2 is then fitted to the sub-pixel scatter of the
  // columns, and steps below 1 px became a fit 7 px off at the marker (rcond still 1e-5, above the test above).
  // (A'A)^-1 = L^-T L^-1, so the gain is |L^-1 e0|^2: one forward substitution.
  double z[6] = {1, 0, 0, 0, 0, 0}, gain = 0;
  chol.forward(z);
  for (double v : z) gain += v * v;
  if (gain > kMaxQuadraticGain) return affine_at(centre, pts, vals, out);
  chol.solve(cu);
  chol.solve(cv);
  out = {static_cast<float>(cu[0]), static_cast<float>(cv[0])};
  return true;
}
// The found (ok) markers among nb: their reference positions and the vectors a[j] - b[j].
void gather(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> ref,
            std::span<const cv::Point2f> a, std::span<const cv::Point2f> b, std::vector<cv::Point2f>& pts,
            std::vector<cv::Point2f>& vals) {
  pts.clear();
  vals.clear();
  for (int j : nb) {
    const auto uj = static_cast<size_t>(j);
    if (!ok[uj]) continue;
    pts.push_back(ref[uj]);
    vals.push_back(a[uj] - b[uj]);
  }
}
// p at least margin px inside an image of this size.
bool inside(cv::Point2f p, cv::Size size, float margin) {
  return p.x >= margin && p.y >= margin && p.x <= static_cast<float>(size.width) - 1 - margin &&
         p.y <= static_cast<float>(size.height) - 1 - margin;
}

// Whether a blob at p is held by one of the markers nb (closer than min_sep to its position); with ok empty every
// marker of nb counts, else only those marked in ok.
bool held_by(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> pos, cv::Point2f p,
             float min_sep) {
  for (int j : nb) {
    const auto uj = static_cast<size_t>(j);
    if ((ok.empty() || ok[uj]) && dist(pos[uj], p) < min_sep) return true;
  }
  return false;
}
// How many of the markers nb marked in ok are displaced (pos - ref) within tol of the displacement d.
int displaced_like(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> ref,
                   std::span<const cv::Point2f> pos, cv::Point2f d, float tol) {
  int alike = 0;
  for (int j : nb) {
    const auto uj = static_cast<size_t>(j);
    alike += ok[uj] && dist(pos[uj] - ref[uj], d) <= tol;
  }
  return alike;
}

// The lattice's two basis steps (median offsets to the neighbours about one spacing away, mostly along +x and
// mostly along +y). false if there are too few.
bool lattice_basis(const std::vector<cv::Point2f>& ref, float spacing, cv::Point2f& b1, cv::Point2f& b2) {
  std::vector<float> ax, ay, bx, by;
  for (size_t i = 0; i < ref.size(); ++i) {
    for (size_t j = 0; j < ref.size(); ++j) {
      if (i == j) continue;
      const cv::Point2f d = ref[j] - ref[i];
      const float l = std::hypot(d.x, d.y);
      if (l < 0.7f * spacing || l > 1.5f * spacing) continue;
      if (std::abs(d.x) > 2.f * std::abs(d.y) && d.x > 0) {
        ax.push_back(d.x);
        ay.push_back(d.y);
      } else if (std::abs(d.y) > 2.f * std::abs(d.x) && d.y > 0) {
        bx.push_back(d.x);
        by.push_back(d.y);
      }
    }
  }
  if (ax.size() < 4 || bx.size() < 4) return false;
  b1 = median_point(ax, ay);
  b2 = median_point(bx, by);
  return true;
}

// The lattice site of a point p: the median of where its nearest markers of ref (up to 8, within 1.6 spacings, one
// lattice step away in the basis b1, b2; skip: an index of ref to leave out, p's own) put it. false if fewer than 3.
bool lattice_site(const std::vector<cv::Point2f>& ref, cv::Point2f p, size_t skip, cv::Point2f b1, cv::Point2f b2,
                  float spacing, cv::Point2f& site) {
  const size_t n = ref.size();
  const float det = b1.x * b2.y - b1.y * b2.x;
  if (n < 4 || std::abs(det) < 1e-3f * spacing * spacing) return false;
  std::vector<std::pair<float, size_t>> d(n);
  for (size_t j = 0; j < n; ++j) d[j] = {j == skip ? 1e30f : dist(p, ref[j]), j};
  const size_t k = std::min<size_t>(8, n - 1);
  std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  std::vector<float> xs, ys;
  for (size_t m = 0; m < k; ++m) {
    if (d[m].first > 1.6f * spacing) break;
    const cv::Point2f o = ref[d[m].second] - p;
    const float a = std::round((o.x * b2.y - o.y * b2.x) / det), b = std::round((b1.x * o.y - b1.y * o.x) / det);
    if ((a == 0 && b == 0) || std::abs(a) > 1 || std::abs(b) > 1) continue;
    const cv::Point2f q = ref[d[m].second] - a * b1 - b * b2;
    xs.push_back(q.x);
    ys.push_back(q.y);
  }
  if (xs.size() < 3) return false;
  site = median_point(xs, ys);
  return true;
}

// Reference markers off their lattice site: the site is where the lattice of the marker's nearest neighbours
// puts it (each neighbour's lattice offset, rounded in the basis b1, b2, and an affine map from lattice offsets to
// the neighbours' positions, evaluated at offset 0: a locally pressed, sheared or distorted lattice is affine over
// one or two spacings). A marker more than max_off px from its site is a scene spot taken for a marker that the
// detector missed or suppressed (weaker, within half a spacing): it is replaced by the steady candidate nearest
// the site if one lies within max_off of it, else dropped (the site is then a hole of the lattice, searched for
// adoption). Returns the number changed.
int snap_to_lattice(std::vector<cv::Point2f>& ref, const std::vector<cv::Point2f>& candidates, float spacing,
                    float max_off) {
  const size_t n = ref.size();
  cv::Point2f b1, b2;
  if (n < 8 || max_off <= 0 || !lattice_basis(ref, spacing, b1, b2)) return 0;
  const float det = b1.x * b2.y - b1.y * b2.x;
  if (std::abs(det) < 1e-3f * spacing * spacing) return 0;
  std::vector<cv::Point2f> site(n);
  std::vector<uint8_t> off(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (lattice_site(ref, ref[i], i, b1, b2, spacing, site[i])) off[i] = dist(ref[i], site[i]) > max_off;
  }
  int changed = 0;
  std::vector<cv::Point2f> out;
  for (size_t i = 0; i < n; ++i) {
    if (!off[i]) {
      out.push_back(ref[i]);
      continue;
    }
    ++changed;
    float best = max_off;
    const cv::Point2f* take = nullptr;
    for (const auto& c : candidates) {
      const float e = dist(c, site[i]);
      if (e < best) {
        best = e;
        take = &c;
      }
    }
    // Not a marker already in the reference (a spot between two markers has one of them as its site).
    if (!take) continue;
    bool taken = false;
    for (size_t j = 0; j < n; ++j) taken = taken || (j != i && dist(ref[j], *take) < 0.5f * spacing);
    if (!taken) out.push_back(*take);
  }
  ref = std::move(out);
  return changed;
}
}  // namespace

std::string_view status_name(TrackingStatus s) {
  switch (s) {
    case TrackingStatus::NoReference:
      return "no_reference";
    case TrackingStatus::Ok:
      return "ok";
    case TrackingStatus::Covered:
      return "covered";
    case TrackingStatus::Jump:
      return "jump";
    case TrackingStatus::BadInput:
      return "bad_input";
  }
  return "unknown";
}

std::string_view check_name(MarkerCheck c) {
  switch (c) {
    case MarkerCheck::Tracked:
      return "tracked";
    case MarkerCheck::Filled:
      return "filled";
    case MarkerCheck::Replaced:
      return "replaced";
    case MarkerCheck::Lost:
      return "lost";
    case MarkerCheck::Refound:
      return "refound";
    case MarkerCheck::Kept:
      return "kept";
    case MarkerCheck::Trusted:
      return "trusted";
    case MarkerCheck::Wide:
      return "wide";
  }
  return "unknown";
}

MarkerTracker::MarkerTracker(TrackerOptions options, DetectorOptions detector)
    : options_(options), detector_(detector), auto_blur_(detector.blur_sigma <= 0) {
  if (options_.reference_frames < 1) {
    throw InvalidInput("TrackerOptions: reference_frames " + std::to_string(options_.reference_frames) +
                       " must be >= 1");
  }
  if (options_.search_fraction <= 0 || options_.gate_fraction <= 0 || options_.neighbours < 1) {
    throw InvalidInput("TrackerOptions: search_fraction, gate_fraction and neighbours must be positive");
  }
  if (!(options_.max_displacement_fraction >= 0)) {
    throw InvalidInput("TrackerOptions: max_displacement_fraction " + std::to_string(options_.max_displacement_fraction) +
                       " must be >= 0 (0: no bound)");
  }
  stats_.reference_frames_left = options_.reference_frames;
}

void MarkerTracker::request_reference() {
  collecting_ = true;
  collected_ = 0;
  candidates_.clear();
  candidate_contrast_.clear();
  stats_.reference_frames_left = options_.reference_frames;
}

TrackingStats MarkerTracker::update(const cv::Mat& image) {
  cv::Mat grey;
  try {
    grey = to_grey(image);
  } catch (const Error& e) {
    stats_.status = TrackingStatus::BadInput;
    stats_.message = e.what();
    return stats_;
  }
  if (grey.cols < 16 || grey.rows < 16) {
    stats_.status = TrackingStatus::BadInput;
    stats_.message = "image " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + " is too small";
    return stats_;
  }
  if (collecting_) {
    if (collected_ > 0 && grey.size() != image_size_) request_reference();  // size changed mid-reference
    collect_reference(grey);
    return stats_;
  }
  if (grey.size() != image_size_) {
    stats_.status = TrackingStatus::BadInput;
    stats_.message = "image " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                     " differs from the reference's " + std::to_string(image_size_.width) + "x" +
                     std::to_string(image_size_.height) + " (request a new reference to change size)";
    return stats_;
  }
  track(grey);
  return stats_;
}

void MarkerTracker::collect_reference(const cv::Mat& grey) {
  stats_ = TrackingStats{};
  stats_.status = TrackingStatus::NoReference;
  if (collected_ == 0) {
    image_size_ = grey.size();
    radius_ = detector_.radius_for(grey.cols);
    auto dets = detector_.detect(grey);
    candidates_.clear();
    candidate_contrast_.clear();
    for (const auto& d : dets) {
      candidates_.push_back({d.position});
      candidate_contrast_.push_back(d.contrast);
    }
    candidate_misses_.assign(candidates_.size(), 0);
    if (static_cast<int>(candidates_.size()) < options_.min_markers) {
      stats_.message = "reference: " + std::to_string(candidates_.size()) + " markers found, need " +
                       std::to_string(options_.min_markers);
      stats_.reference_frames_left = options_.reference_frames;
      candidates_.clear();
      return;  // try again on the next frame
    }
    std::vector<cv::Point2f> first;
    for (const auto& c : candidates_) first.push_back(c.front());
    spacing_ = median_spacing(first);
    if (spacing_ <= 0) spacing_ = 8.f * radius_;
    if (options_.complete_lattice && first.size() >= 8) {
      for (const auto& d : complete_lattice(grey, first)) {
        candidates_.push_back({d.position});
        candidate_contrast_.push_back(d.contrast);
        candidate_misses_.push_back(0);
      }
    }
  } else {
    const float search = std::max(1.f, 0.25f * spacing_);
    for (size_t i = 0; i < candidates_.size(); ++i) {
      auto d = detector_.refine(grey, candidates_[i].back(), search, radius_, options_.complete_lattice);
      if (d) {
        candidates_[i].push_back(d->position);
      } else {
        ++candidate_misses_[i];
      }
    }
  }
  ++collected_;
  stats_.expected = static_cast<int>(candidates_.size());
  stats_.tracked = stats_.expected;
  stats_.reference_frames_left = options_.reference_frames - collected_;
  stats_.message = "taking reference";
  if (collected_ >= options_.reference_frames) finish_reference(grey);
}

void MarkerTracker::finish_reference(const cv::Mat& grey) {
  // Markers are steady, the scene is not. If the gel itself moves during the reference (a contact already
  // going on), most markers move: the threshold then follows their typical motion.
  std::vector<float> devs;
  for (const auto& h : candidates_) {
    cv::Point2f m(0, 0);
    for (const auto& p : h) m += p;
    m *= 1.f / static_cast<float>(h.size());
    float dev = 0;
    for (const auto& p : h) dev = std::max(dev, dist(p, m));
    devs.push_back(dev);
  }
  const float max_motion = std::max(options_.max_reference_motion, 3.f * median_of(devs));
  const int max_misses = static_cast<int>(options_.max_reference_misses * static_cast<float>(collected_));
  std::vector<cv::Point2f> mean;
  std::vector<float> contrast;
  for (size_t i = 0; i < candidates_.size(); ++i) {
    const auto& h = candidates_[i];
    if (candidate_misses_[i] > max_misses) continue;
    cv::Point2f m(0, 0);
    for (const auto& p : h) m += p;
    m *= 1.f / static_cast<float>(h.size());
    float dev = 0;
    for (const auto& p : h) dev = std::max(dev, dist(p, m));
    if (dev <= max_motion) {
      mean.push_back(m);
      contrast.push_back(candidate_contrast_[i]);
    }
  }
  // Spots of the scene seen between the markers: closer than half the spacing to a stronger marker.
  const float spacing = median_spacing(mean);
  std::vector<size_t> order(mean.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return contrast[a] > contrast[b]; });
  std::vector<cv::Point2f> ref;
  for (size_t k : order) {
    bool close = false;
    for (const auto& r : ref) {
      if (dist(r, mean[k]) < 0.5f * spacing) {
        close = true;
        break;
      }
    }
    if (!close) ref.push_back(mean[k]);
  }
  // Lattice membership: markers have neighbours about one spacing away; scene spots between them do not.
  if (ref.size() >= 8) {
    const float m = median_spacing(ref);
    std::vector<cv::Point2f> lattice, dropped;
    for (size_t i = 0; i < ref.size(); ++i) {
      int hits = 0;
      for (size_t j = 0; j < ref.size(); ++j) {
        const float d = dist(ref[i], ref[j]);
        hits += (i != j && d >= 0.85f * m && d <= 1.3f * m);
      }
      (hits >= 2 ? lattice : dropped).push_back(ref[i]);
    }
    // Markers of the lattice's outer ring, or beside a patch of markers the clutter hid, have fewer than two of those
    // neighbours left (a corner's two are the row's and the column's): one exactly a lattice step away (one basis
    // step, or a diagonal one) re-admits them, where a scene spot between markers sits off every step.
    cv::Point2f b1, b2;
    if (options_.readmit_fraction > 0 && lattice.size() >= 8 && lattice_basis(lattice, m, b1, b2)) {
      const cv::Point2f steps[] = {b1, -b1, b2, -b2, b1 + b2, b1 - b2, -b1 + b2, -b1 - b2};
      const float tol = options_.readmit_fraction * m;
      const size_t members = lattice.size();
      for (const auto& p : dropped) {
        bool step = false;
        for (size_t k = 0; k < members && !step; ++k)
          for (const auto& o : steps) step = step || dist(p, lattice[k] + o) < tol;
        if (step) lattice.push_back(p);
      }
    }
    ref = std::move(lattice);
    // Scene spots taken for a marker the detector missed or suppressed, off the lattice's site for it.
    snap_to_lattice(ref, mean, spacing, options_.lattice_fraction * spacing);
  }
  // A stable, human-friendly order: row bands of half a spacing, then x.
  const float band = std::max(1.f, 0.5f * spacing);
  std::sort(ref.begin(), ref.end(), [band](const cv::Point2f& a, const cv::Point2f& b) {
    const int ra = static_cast<int>(std::floor(a.y / band)), rb = static_cast<int>(std::floor(b.y / band));
    return ra != rb ? ra < rb : a.x < b.x;
  });
  candidates_.clear();
  candidate_contrast_.clear();
  candidate_misses_.clear();
  collected_ = 0;
  if (static_cast<int>(ref.size()) < options_.min_markers) {
    stats_.status = TrackingStatus::NoReference;
    stats_.message = "reference: only " + std::to_string(ref.size()) + " steady markers, need " +
                     std::to_string(options_.min_markers) + "; retrying";
    stats_.reference_frames_left = options_.reference_frames;
    return;
  }
  // The markers' edge blur for the sub-pixel fit, measured on them (unless given).
  if (auto_blur_ && detector_.options().subpixel_fit) {
    const float blur = detector_.estimate_blur(grey, ref, radius_);
    detector_.set_blur_sigma(blur > 0 ? blur : 0.f);
  }
  install_reference(std::move(ref), true);
  measure_edge_radii(grey, 0);
}

void MarkerTracker::measure_edge_radii(const cv::Mat& grey, size_t first) {
  // Each marker's edge radius (the radial edges' circle) where its edge is clean in this frame (clean_edge); -1 (not
  // clean: unknown, and a spot of the scene may stand for the marker) otherwise.
  edge_r_.resize(reference_.size(), 0.f);
  if (options_.kept_edge_radius <= 0 && options_.trusted_edge_radius <= 0) return;
  for (size_t i = first; i < reference_.size(); ++i) {
    const auto d = detector_.refine(grey, positions_[i], 1.f, radius_);
    edge_r_[i] = d && clean_edge(*d) ? d->edge_radius : -1.f;
  }
}

bool MarkerTracker::clean_edge(const Detection& d) const {
  return d.edge_rays >= kCleanEdgeRays && d.edge_rms <= kCleanEdgeRms * radius_;
}

bool MarkerTracker::edge_mismatch(size_t i, const std::optional<Detection>& d) const {
  const float tol = options_.kept_edge_radius;
  if (tol <= 0 || !d || i >= edge_r_.size() || edge_r_[i] <= 0 || d->edge_rays == 0) return false;
  return std::abs(d->edge_radius - edge_r_[i]) > tol * edge_r_[i];
}

std::vector<Detection> MarkerTracker::complete_lattice(const cv::Mat& grey, const std::vector<cv::Point2f>& ref) const {
  // Holes of the marker lattice: markers next to dark clutter, or partly over it, fail the full-frame
  // detector's shape tests. The lattice says where they are: one basis step from a candidate with no
  // candidate there. Each hole is searched (as a tracked marker would be) in the first reference frame;
  // what is found there becomes a candidate and passes the same steadiness and lattice tests as the others.
  std::vector<Detection> out;
  const float spacing = median_spacing(ref);
  if (spacing <= 0) return out;
  cv::Point2f b1, b2;
  if (!lattice_basis(ref, spacing, b1, b2)) return out;
  const float margin = 2.5f * radius_;
  const float search = std::max(1.f, options_.search_fraction * spacing);
  std::vector<cv::Point2f> all = ref;
  for (int round = 0; round < 2; ++round) {
    std::vector<cv::Point2f> added;
    const size_t n = all.size();
    for (size_t i = 0; i < n; ++i) {
      for (const cv::Point2f b : {b1, -b1, b2, -b2}) {
        const cv::Point2f c = all[i] + b;
        if (!inside(c, grey.size(), margin)) continue;
        auto near = [&](const std::vector<cv::Point2f>& v, cv::Point2f p, float r) {
          for (const auto& q : v)
            if (dist(q, p) < r) return true;
          return false;
        };
        if (near(all, c, 0.35f * spacing) || near(added, c, 0.35f * spacing)) continue;
        auto d = detector_.refine(grey, c, search, radius_, true);
        if (!d || dist(d->position, c) > search) continue;
        if (near(all, d->position, 0.35f * spacing) || near(added, d->position, 0.35f * spacing)) continue;
        added.push_back(d->position);
        out.push_back(*d);
      }
    }
    if (added.empty()) break;
    all.insert(all.end(), added.begin(), added.end());
  }
  return out;
}

void MarkerTracker::install_reference(std::vector<cv::Point2f> ref, bool holes) {
  reference_ = std::move(ref);
  positions_ = reference_;
  previous_ = reference_;
  was_tracked_.assign(reference_.size(), 1);
  field_positions_ = reference_;
  tracked_.assign(reference_.size(), 1);
  checks_.assign(reference_.size(), {});
  score_.assign(reference_.size(), 0.f);
  leads_.assign(reference_.size(), {});
  repair_.assign(reference_.size(), {});
  banded_.assign(reference_.size(), 0);
  edge_r_.assign(reference_.size(),
                 0.f);  // measured by finish_reference; unknown for a reference given by set_reference
  history_.clear();
  run_.clear();
  history_at_ = 0;
  spacing_ = median_spacing(reference_);
  if (spacing_ <= 0) spacing_ = 8.f * radius_;
  build_neighbours();
  holes_.clear();
  if (holes && options_.adopt_markers) find_holes();
  const size_t n = reference_.size();
  collecting_ = false;
  ++reference_version_;
  ++marker_set_version_;
  stats_ = TrackingStats{};
  stats_.status = TrackingStatus::Ok;
  stats_.expected = static_cast<int>(n);
  stats_.tracked = static_cast<int>(n);
  stats_.message = "reference taken";
}

void MarkerTracker::build_neighbours() {
  const size_t n = reference_.size();
  const size_t k = std::min(static_cast<size_t>(options_.neighbours), n > 0 ? n - 1 : 0);
  neighbours_.assign(n, {});
  std::vector<std::pair<float, int>> d(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) d[j] = {i == j ? 1e30f : dist(reference_[i], reference_[j]), static_cast<int>(j)};
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    for (size_t m = 0; m < k; ++m) neighbours_[i].push_back(d[m].second);
  }
  const size_t kw = std::min<size_t>(2 * k, n > 0 ? n - 1 : 0);
  wide_neighbours_.assign(n, {});
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) d[j] = {i == j ? 1e30f : dist(reference_[i], reference_[j]), static_cast<int>(j)};
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(kw), d.end());
    for (size_t m = 0; m < kw; ++m) wide_neighbours_[i].push_back(d[m].second);
  }
}

void MarkerTracker::add_neighbours(size_t first) {
  // Markers first.. appended: their own lists in full, the others' updated where a new marker is nearer than
  // their farthest listed one (O(n) per marker instead of build_neighbours' O(n^2 log k)).
  const size_t n = reference_.size();
  const size_t k = std::min(static_cast<size_t>(options_.neighbours), n > 0 ? n - 1 : 0);
  const size_t kw = std::min<size_t>(2 * k, n > 0 ? n - 1 : 0);
  neighbours_.resize(n);
  wide_neighbours_.resize(n);
  std::vector<std::pair<float, int>> d(n);
  for (size_t i = first; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) d[j] = {i == j ? 1e30f : dist(reference_[i], reference_[j]), static_cast<int>(j)};
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(kw), d.end());
    neighbours_[i].clear();
    wide_neighbours_[i].clear();
    for (size_t m = 0; m < kw; ++m) {
      if (m < k) neighbours_[i].push_back(d[m].second);
      wide_neighbours_[i].push_back(d[m].second);
    }
  }
  const auto insert = [&](std::vector<int>& list, size_t i, int q, size_t cap) {
    const float dq = dist(reference_[i], reference_[static_cast<size_t>(q)]);
    size_t at = 0;
    while (at < list.size() && dist(reference_[i], reference_[static_cast<size_t>(list[at])]) <= dq) ++at;
    if (at >= cap) return;
    list.insert(list.begin() + static_cast<std::ptrdiff_t>(at), q);
    if (list.size() > cap) list.pop_back();
  };
  for (size_t i = 0; i < first; ++i) {
    for (size_t q = first; q < n; ++q) {
      insert(neighbours_[i], i, static_cast<int>(q), k);
      insert(wide_neighbours_[i], i, static_cast<int>(q), kw);
    }
  }
}

void MarkerTracker::hole_neighbours() {
  const size_t n = reference_.size();
  const size_t k = std::min(static_cast<size_t>(options_.neighbours), n);
  const size_t kw = std::min(2 * k, n);
  std::vector<std::pair<float, int>> d(n);
  for (auto& h : holes_) {
    for (size_t j = 0; j < n; ++j) d[j] = {dist(reference_[j], h.at), static_cast<int>(j)};
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(kw), d.end());
    h.nb.clear();
    h.wide.clear();
    for (size_t m = 0; m < kw; ++m) {
      if (m < k) h.nb.push_back(d[m].second);
      h.wide.push_back(d[m].second);
    }
    h.site = site_of(h.at, n).value_or(h.at);
  }
}

void MarkerTracker::find_holes() {
  // Holes of the reference's lattice: one basis step from a marker (or, in a second round, from a hole), no
  // marker there, inside the lattice (at least two reference markers within 1.3 spacings: positions beyond the
  // lattice's edge have one); with adopt_outer also one basis step beyond its edge (a row or column hidden while the
  // reference was taken), from a marker only.
  holes_.clear();
  const size_t n = reference_.size();
  cv::Point2f b1, b2;
  if (n < 8 || !lattice_basis(reference_, spacing_, b1, b2)) return;
  basis_[0] = b1;
  basis_[1] = b2;
  std::vector<cv::Point2f> all = reference_;  // the reference markers and the holes found so far
  for (int round = 0; round < 2; ++round) {
    const size_t m = all.size();
    for (size_t i = 0; i < m; ++i) {
      for (const cv::Point2f c : free_sites_around(all[i])) {
        int near = 0;
        for (const auto& q : reference_) near += dist(q, c) < 1.3f * spacing_;
        if (near < 2 && (!options_.adopt_outer || round > 0)) continue;
        all.push_back(c);
        Hole h;
        h.at = c;
        holes_.push_back(h);
      }
    }
  }
  hole_neighbours();
}

std::vector<cv::Point2f> MarkerTracker::free_sites_around(cv::Point2f p) const {
  const float margin = 2.5f * radius_;
  std::vector<cv::Point2f> out;
  for (const cv::Point2f b : {basis_[0], -basis_[0], basis_[1], -basis_[1]}) {
    const cv::Point2f c = p + b;
    if (!inside(c, image_size_, margin)) continue;
    bool taken = false;
    for (const auto& q : reference_) taken = taken || dist(q, c) < 0.35f * spacing_;
    for (const auto& q : holes_) taken = taken || dist(q.at, c) < 0.35f * spacing_;
    if (!taken) out.push_back(c);
  }
  return out;
}

std::optional<cv::Point2f> MarkerTracker::site_of(cv::Point2f p, size_t skip) const {
  cv::Point2f site;
  if (!lattice_site(reference_, p, skip, basis_[0], basis_[1], spacing_, site)) return std::nullopt;
  return site;
}

cv::Point2f MarkerTracker::Hole::rest() const { return mean_of(run); }

void MarkerTracker::adopt(const cv::Mat& grey) {
  // Markers missing from the reference, searched in the lattice's holes while the gel around them is still (its
  // tracked neighbours moved less than adopt_still_px in median, so position - their displacement estimates the
  // marker's rest position closely); found steadily for reference_frames frames in a row (or adopt_fast_frames
  // within adopt_fast_px), they join it. On a moving gel: adopt_moving.
  const float still_px = options_.adopt_still_px * static_cast<float>(image_size_.width) / 640.f;
  const float search = std::max(1.f, 0.25f * spacing_);
  const float min_sep = 0.5f * spacing_;
  ++frame_;
  std::vector<cv::Point2f> pts, vals;
  std::vector<float> moved;
  std::vector<size_t> ready;
  for (size_t h = 0; h < holes_.size(); ++h) {
    Hole& hole = holes_[h];
    gather(hole.nb, tracked_, reference_, positions_, reference_, pts, vals);
    moved.clear();
    for (const auto& v : vals) moved.push_back(std::hypot(v.x, v.y));
    if (pts.size() < 3) {
      hole.run.clear();
      hole.moving.clear();
      continue;
    }
    if (median_of(moved) >= still_px) {
      hole.run.clear();
      if (adopt_moving(grey, hole)) ready.push_back(h);
      continue;
    }
    hole.moving.clear();
    // A hole not found in many still frames in a row (a marker hidden for long, or none) is searched every 4th.
    if (hole.misses >= 10 && (frame_ + h) % 4 != 0) continue;
    cv::Point2f disp;
    affine_at(hole.at, pts, vals, disp);
    const cv::Point2f expect = hole.at + disp;
    const cv::Point2f from = hole.run.empty() ? expect : hole.last;
    auto det = detector_.refine(grey, from, search, radius_, true);
    bool ok = det && dist(det->position, expect) < 0.2f * spacing_;
    if (ok) {
      for (int j : hole.nb) {
        if (dist(positions_[static_cast<size_t>(j)], det->position) < min_sep) ok = false;
      }
    }
    if (!ok) {
      hole.run.clear();
      ++hole.misses;
      continue;
    }
    hole.misses = 0;
    const cv::Point2f est = det->position - disp;
    if (!hole.run.empty() && dist(est, hole.rest()) > options_.max_reference_motion) hole.run.clear();
    hole.run.push_back(est);
    hole.last = det->position;
    // Found steadily for reference_frames frames (within max_reference_motion of the running mean), or for
    // adopt_fast_frames with every estimate within adopt_fast_px of their mean.
    const int hits = static_cast<int>(hole.run.size());
    cv::Point2f rest = hole.rest();
    bool steady = hits >= options_.reference_frames;
    if (!steady && options_.adopt_fast_frames > 0 && hits >= options_.adopt_fast_frames) {
      steady = all_within(hole.run, rest, options_.adopt_fast_px);
      if (!steady && options_.adopt_slide_fraction > 0) {
        // The last adopt_fast_frames estimates alone (the clutter that biased the first ones has moved on).
        std::vector<cv::Point2f> last(hole.run.end() - options_.adopt_fast_frames, hole.run.end());
        const cv::Point2f m = mean_of(last);
        const auto site = site_of(m, reference_.size());
        if (all_within(last, m, options_.adopt_fast_px) &&
            !(site && dist(m, *site) > options_.adopt_slide_fraction * spacing_)) {
          steady = true;
          hole.run = std::move(last);
          rest = m;
        }
      }
    }
    if (!steady && options_.adopt_near_frames > 0 && hits >= options_.adopt_near_frames) {
      // Sooner when the rest estimates agree within adopt_near_px and lie on the hole's lattice site
      // (adopt_near_fraction): clutter standing beside a marker gives steady estimates too, but off the site.
      const auto site =
          all_within(hole.run, rest, options_.adopt_near_px) ? site_of(rest, reference_.size()) : std::nullopt;
      steady = site && dist(rest, *site) <= options_.adopt_near_fraction * spacing_;
    }
    if (!steady) continue;
    // Not a scene spot beside the site: the rest position must lie within lattice_fraction spacings of the lattice
    // site its reference neighbours put it at (the reference markers' test, snap_to_lattice).
    if (options_.lattice_fraction > 0) {
      const auto site = site_of(rest, reference_.size());
      if (site && dist(rest, *site) > options_.lattice_fraction * spacing_) {
        hole.run.clear();
        continue;
      }
    }
    ready.push_back(h);
  }
  if (ready.empty()) return;
  for (size_t h : ready) {
    const Hole& hole = holes_[h];
    const bool moving = !hole.moving.empty();  // found on a moving gel (adopt_moving)
    const cv::Point2f last = moving ? hole.moving_last : hole.last;
    reference_.push_back(moving ? (hole.rough ? hole.site : mean_of(hole.moving)) : hole.rest());  // adopt_moving
    positions_.push_back(last);
    previous_.push_back(last);
    was_tracked_.push_back(0);  // no step measured yet
    field_positions_.push_back(last);
    tracked_.push_back(1);
    checks_.push_back({});
    score_.push_back(0.f);  // not measured in this frame's tracking: not trusted over its neighbours' fit
    leads_.emplace_back();
    banded_.push_back(0);
  }
  for (size_t k = ready.size(); k-- > 0;) holes_.erase(holes_.begin() + static_cast<std::ptrdiff_t>(ready[k]));
  add_neighbours(reference_.size() - ready.size());
  measure_edge_radii(grey, reference_.size() - ready.size());
  if (options_.adopt_outer) {
    // The lattice grown by the adopted markers: sites one basis step from them with no marker or hole there are holes
    // too (a second hidden row beyond a first).
    for (size_t i = reference_.size() - ready.size(); i < reference_.size(); ++i) {
      for (const cv::Point2f c : free_sites_around(reference_[i])) {
        Hole nh;
        nh.at = c;
        holes_.push_back(nh);
      }
    }
  }
  hole_neighbours();
  ++marker_set_version_;
  stats_.expected = static_cast<int>(reference_.size());
  stats_.tracked += static_cast<int>(ready.size());
}

bool MarkerTracker::adopt_moving(const cv::Mat& grey, Hole& hole) {
  // A hole on a moving gel: its marker is where its tracked neighbours' fit (quadratic where they surround it, else
  // affine: an outer site's neighbours lie on one side) moves the hole's lattice site. A clean disc found there, held
  // by no neighbour, adopt_moving_frames frames in a row with its rest estimates (position minus the fit's
  // displacement) agreeing within adopt_fast_px and their mean on the site, is adopted (true) at that mean, or at the
  // site where the neighbours' own residuals say the fit does not follow the field (adopt_moving_residual_px). A spot
  // of the scene that stands while the gel moves gives drifting estimates.
  if (options_.adopt_moving_frames <= 0) {
    hole.moving.clear();
    return false;
  }
  std::vector<cv::Point2f> pts, vals;
  gather(hole.wide, tracked_, reference_, positions_, reference_, pts, vals);
  cv::Point2f disp;
  if (pts.size() < 3 || !local_fit_at(hole.site, pts, vals, spacing_, disp)) {
    hole.moving.clear();
    return false;
  }
  // Where the fit does not follow the field (its neighbours are off their own fits: a steep or uneven field), the rest
  // estimates are off by about as much (2-5 px seen at 640x480): the marker is then adopted at its lattice site.
  std::vector<float> residuals;
  for (int j : hole.wide)
    if (tracked_[static_cast<size_t>(j)]) residuals.push_back(checks_[static_cast<size_t>(j)].residual);
  const bool rough =
      options_.adopt_moving_residual_px > 0 &&
      median_of(residuals) > options_.adopt_moving_residual_px * static_cast<float>(image_size_.width) / 640.f;
  const float tol = std::max(1.f, options_.lattice_fraction * spacing_);
  const cv::Point2f expect = hole.site + disp;
  const auto det = detector_.refine(grey, expect, tol, radius_);
  if (!det || det->score < options_.adopt_moving_ncc || dist(det->position, expect) > tol ||
      held_by(hole.wide, {}, positions_, det->position, 0.5f * spacing_)) {
    hole.moving.clear();
    return false;
  }
  const cv::Point2f est = det->position - disp;
  if (!hole.moving.empty() && dist(est, mean_of(hole.moving)) > options_.adopt_fast_px) hole.moving.clear();
  if (hole.moving.empty()) hole.rough = false;
  hole.rough = hole.rough || rough;
  hole.moving.push_back(est);
  hole.moving_last = det->position;
  if (static_cast<int>(hole.moving.size()) < options_.adopt_moving_frames) return false;
  const cv::Point2f rest = mean_of(hole.moving);
  const bool steady = dist(rest, hole.site) <= options_.lattice_fraction * spacing_ &&
                      all_within(hole.moving, rest, options_.adopt_fast_px);
  if (!steady) hole.moving.erase(hole.moving.begin());  // a sliding window of the last frames
  return steady;
}

void MarkerTracker::set_reference(std::span<const cv::Point2f> reference, cv::Size image) {
  if (reference.empty()) throw InvalidInput("MarkerTracker::set_reference: empty marker list");
  if (image.width < 16 || image.height < 16) {
    throw InvalidInput("MarkerTracker::set_reference: image size " + std::to_string(image.width) + "x" +
                       std::to_string(image.height) + " is too small");
  }
  for (size_t i = 0; i < reference.size(); ++i) {
    if (!std::isfinite(reference[i].x) || !std::isfinite(reference[i].y)) {
      throw InvalidInput("MarkerTracker::set_reference: position of marker " + std::to_string(i) + " is not finite");
    }
  }
  image_size_ = image;
  radius_ = detector_.radius_for(image.width);
  candidates_.clear();
  collected_ = 0;
  install_reference({reference.begin(), reference.end()}, false);
}

int MarkerTracker::track_pass(const cv::Mat& grey, std::span<const cv::Point2f> predicted,
                              std::vector<cv::Point2f>& found, std::vector<uint8_t>& ok, std::vector<float>& score,
                              std::vector<uint8_t>& weak) const {
  const float search = std::max(1.f, options_.search_fraction * spacing_);
  int count = 0;
  for (size_t i = 0; i < predicted.size(); ++i) {
    if (ok[i]) {
      ++count;
      continue;
    }
    auto d = detector_.refine(grey, predicted[i], search, radius_);
    bool relaxed = false;
    if (!d && options_.relaxed_tracking && i < tracked_.size() && (tracked_[i] || options_.relaxed_edge_rms > 0)) {
      // Tracked in the last frame, missed by the detector's tests now (dark clutter touching the marker): its identity
      // is known, so the relaxed tests are used, near the prediction only. A marker not tracked in the last frame has
      // no track to vouch for it: found so, it must also show a circular edge (relaxed_edge_rms;
      // relaxed_near_fraction).
      d = detector_.refine(grey, predicted[i], 0.5f * search, radius_, true);
      if (d && dist(d->position, predicted[i]) > 0.5f * search) d.reset();
      if (d && !tracked_[i] &&
          !(d->edge_rays >= kReacquireEdgeRays && d->edge_rms <= options_.relaxed_edge_rms * radius_) &&
          !(d->edge_rays >= options_.relaxed_near_rays && d->edge_rms <= options_.relaxed_near_rms * radius_ &&
            dist(d->position, predicted[i]) <= options_.relaxed_near_fraction * radius_))
        d.reset();
      relaxed = d.has_value();
    }
    if (d && dist(d->position, predicted[i]) <= search + radius_) {
      found[i] = d->position;
      score[i] = d->score;
      ok[i] = 1;
      weak[i] = relaxed;
      ++count;
    }
  }
  return count;
}

void MarkerTracker::enforce_consistency(std::span<const cv::Point2f> predicted, std::vector<cv::Point2f>& found,
                                        std::vector<uint8_t>& ok) const {
  const size_t n = reference_.size();
  // Gating (identity safety under fast slip): the step must agree with the affine fit of the found
  // neighbours' steps (a translation, rotation, shear or dilation of the neighbourhood is affine; a track
  // that jumped to another marker or to clutter is not).
  const float gate = options_.gate_fraction * spacing_;
  std::vector<uint8_t> keep = ok;
  std::vector<cv::Point2f> pts, vals;
  for (size_t i = 0; i < n; ++i) {
    if (!ok[i]) continue;
    gather(options_.quadratic_fits ? wide_neighbours_[i] : neighbours_[i], ok, reference_, found, positions_, pts,
           vals);
    if (pts.size() < 2) continue;  // no consensus to check against
    cv::Point2f fit;
    local_fit_at(reference_[i], pts, vals, spacing_, fit);
    if (dist(found[i] - positions_[i], fit) > gate) keep[i] = 0;
  }
  ok = keep;
  one_to_one(predicted, found, ok);
}

void MarkerTracker::one_to_one(std::span<const cv::Point2f> predicted, const std::vector<cv::Point2f>& found,
                               std::vector<uint8_t>& ok) const {
  // Never two markers on one blob: of two found closer than half the spacing, the one farther from its
  // prediction is dropped. Two markers on one blob are reference neighbours.
  const float min_sep = 0.5f * spacing_;
  for (size_t i = 0; i < reference_.size(); ++i) {
    if (!ok[i]) continue;
    for (int jj : neighbours_[i]) {
      const auto j = static_cast<size_t>(jj);
      if (!ok[j] || dist(found[i], found[j]) >= min_sep) continue;
      if (dist(found[i], predicted[i]) <= dist(found[j], predicted[j])) {
        ok[j] = 0;
      } else {
        ok[i] = 0;
        break;
      }
    }
  }
}

int MarkerTracker::grow(const cv::Mat& grey, std::vector<cv::Point2f>& predicted, std::vector<cv::Point2f>& found,
                        std::vector<uint8_t>& ok, std::vector<float>& score) const {
  // Missed markers are searched again where their found neighbours' displacements put them (affine fit about
  // the marker: exact for a locally rotating, sliding or dilating gel), ring by ring from the found ones
  // inward, so a patch that moved too far for the constant-velocity prediction (the release of a twist, the
  // onset of slip) is recovered from its border.
  const size_t n = reference_.size();
  const float search = std::max(1.f, options_.search_fraction * spacing_);
  const float min_sep = 0.5f * spacing_;
  std::vector<cv::Point2f> pts, vals;
  int added_total = 0;
  for (int round = 0; round < 4; ++round) {
    std::vector<cv::Point2f> try_at(n);
    std::vector<uint8_t> want(n, 0);
    for (size_t i = 0; i < n; ++i) {
      if (ok[i]) continue;
      gather(neighbours_[i], ok, reference_, found, reference_, pts, vals);
      if (pts.empty()) continue;
      cv::Point2f disp;
      affine_at(reference_[i], pts, vals, disp);
      const cv::Point2f at = reference_[i] + disp;
      if (dist(at, predicted[i]) < 0.5f) continue;  // searched there already
      try_at[i] = at;
      want[i] = 1;
    }
    int added = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!want[i]) continue;
      predicted[i] = try_at[i];
      auto d = detector_.refine(grey, try_at[i], search, radius_);
      if (!d || dist(d->position, try_at[i]) > search || held_by(neighbours_[i], ok, found, d->position, min_sep))
        continue;
      found[i] = d->position;
      score[i] = d->score;
      ok[i] = 2;  // found this round: used as a neighbour from the next round on
      ++added;
    }
    for (auto& v : ok) v = v ? 1 : 0;
    added_total += added;
    if (added == 0) break;
  }
  return added_total;
}

int MarkerTracker::from_neighbours(const cv::Mat& grey, std::vector<cv::Point2f>& found, std::vector<uint8_t>& ok,
                                   std::vector<float>& score) const {
  // Markers still missing after the growth are searched where each found neighbour's own displacement puts them
  // (not the fit of all of them): across a crease the field is two-sided, e.g. a thin edge pressed into the gel
  // pushes the two sides apart by +-7 px at 320x240, and a marker the edge passes over when it slides, rolls or
  // twists flips from one side's displacement to the other's in a frame (a step of 0.7 spacings), which the
  // constant-velocity prediction and the fit of neighbours straddling the crease both miss by half of it. Taken
  // only as a clean disc (correlation >= neighbour_ncc) that no found neighbour holds.
  const size_t n = reference_.size();
  const float search = std::max(1.f, options_.search_fraction * spacing_);
  const float min_sep = 0.5f * spacing_;
  int added = 0;
  std::vector<cv::Point2f> tried;
  for (size_t i = 0; i < n; ++i) {
    if (ok[i]) continue;
    tried.clear();
    std::optional<Detection> best;
    for (int jj : neighbours_[i]) {
      const auto j = static_cast<size_t>(jj);
      if (!ok[j]) continue;
      const cv::Point2f at = reference_[i] + (found[j] - reference_[j]);
      bool again = false;
      for (const auto& t : tried) again = again || dist(t, at) < 0.5f * search;
      if (again) continue;
      tried.push_back(at);
      auto d = detector_.refine(grey, at, search, radius_);
      if (!d || dist(d->position, at) > search || d->score < options_.neighbour_ncc) continue;
      if (best && best->score >= d->score) continue;
      // One side of a crease: at least two found neighbours displaced like the candidate (a scene spot where a
      // single neighbour's displacement lands is no side of the field).
      if (!held_by(wide_neighbours_[i], ok, found, d->position, min_sep) &&
          displaced_like(neighbours_[i], ok, reference_, found, d->position - reference_[i], search) >= 2)
        best = d;
    }
    if (!best) continue;
    found[i] = best->position;
    score[i] = best->score;
    ok[i] = 1;
    ++added;
  }
  return added;
}

bool MarkerTracker::vote_shift(const cv::Mat& grey, std::span<const cv::Point2f> predicted, cv::Point2f& shift) const {
  const auto dets = detector_.detect(grey);
  if (dets.size() < static_cast<size_t>(options_.min_markers)) return false;
  const int range = static_cast<int>(std::ceil(1.5f * spacing_));
  const int side = 2 * range + 1;
  std::vector<int> hist(static_cast<size_t>(side * side), 0);
  for (const auto& p : predicted) {
    for (const auto& d : dets) {
      const int bx = static_cast<int>(std::lround(d.position.x - p.x)) + range;
      const int by = static_cast<int>(std::lround(d.position.y - p.y)) + range;
      if (bx < 0 || by < 0 || bx >= side || by >= side) continue;
      ++hist[static_cast<size_t>(by * side + bx)];
    }
  }
  int best = 0;
  int best_x = range, best_y = range;
  for (int y = 1; y + 1 < side; ++y) {
    for (int x = 1; x + 1 < side; ++x) {
      int s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s += hist[static_cast<size_t>((y + dy) * side + x + dx)];
      if (s > best) {
        best = s;
        best_x = x;
        best_y = y;
      }
    }
  }
  if (best < options_.min_markers) return false;
  shift = {static_cast<float>(best_x - range), static_cast<float>(best_y - range)};
  return true;
}

void MarkerTracker::fill(const std::vector<cv::Point2f>& found, const std::vector<uint8_t>& ok) {
  const size_t n = reference_.size();
  std::vector<float> xs, ys;
  for (size_t i = 0; i < n; ++i) {
    if (ok[i]) {
      xs.push_back(found[i].x - reference_[i].x);
      ys.push_back(found[i].y - reference_[i].y);
    }
  }
  const bool any = !xs.empty();
  const cv::Point2f global = any ? median_point(xs, ys) : cv::Point2f(0, 0);
  const float bound = displacement_bound();
  std::vector<cv::Point2f> next(n), pts, vals;
  for (size_t i = 0; i < n; ++i) {
    if (ok[i]) {
      next[i] = found[i];
      continue;
    }
    if (!any) {
      next[i] = positions_[i];  // nothing to go by: hold
      continue;
    }
    gather(neighbours_[i], ok, reference_, found, reference_, pts, vals);
    cv::Point2f disp = global;
    if (!pts.empty()) affine_at(reference_[i], pts, vals, disp);
    if (bound > 0 && std::hypot(disp.x, disp.y) > bound) disp = global;
    next[i] = reference_[i] + disp;
  }
  previous_ = positions_;
  was_tracked_ = tracked_;
  positions_ = std::move(next);
  tracked_ = ok;
}

void MarkerTracker::remember() {
  // The last drift_frames frames' positions (a ring) and how many frames in a row each marker has been tracked.
  const size_t n = reference_.size();
  const auto k = static_cast<size_t>(std::max(0, options_.drift_frames));
  if (k == 0) return;
  if (history_.size() != k) history_.assign(k, {});
  for (auto& h : history_) h.resize(n, positions_[0]);
  run_.resize(n, 0);
  for (size_t i = 0; i < n; ++i) run_[i] = tracked_[i] ? run_[i] + 1 : 0;
  history_[history_at_] = positions_;
  history_at_ = (history_at_ + 1) % k;
}

bool MarkerTracker::slides_over_still_gel(size_t i) const {
  // A track that moved over the last drift_frames frames while its neighbours, tracked all along, stood (a stable
  // contact, an untouched gel): its marker did not move, the track follows the scene (the tip of a dark stick of
  // the scene sliding past a marker at 1 px per frame, too slow for the step test, 16 px off in 25 frames beside a
  // thin edge, where the neighbours' fit residuals are large and excused it).
  const auto k = static_cast<size_t>(std::max(0, options_.drift_frames));
  if (k == 0 || history_.size() != k || i >= run_.size() || run_[i] < static_cast<int>(k)) return false;
  const auto& then = history_[history_at_];  // the positions drift_frames frames ago
  // The neighbours' median motion is under sqrt(2) x still when they stand (more than half of them move less than
  // still, so does each component's median): a track that moved less than the threshold minus that cannot pass
  // (most tracks; no neighbour is looked at then).
  const float still = options_.drift_still_px * static_cast<float>(image_size_.width) / 640.f;
  const float slide = options_.drift_fraction * spacing_;
  const cv::Point2f own = positions_[i] - then[i];
  if (std::hypot(own.x, own.y) <= slide - std::sqrt(2.f) * still) return false;
  std::vector<float> xs, ys, moved;
  for (int jj : neighbours_[i]) {
    const auto j = static_cast<size_t>(jj);
    if (j >= run_.size() || !tracked_[j] || run_[j] < static_cast<int>(k)) continue;
    const cv::Point2f m = positions_[j] - then[j];
    xs.push_back(m.x);
    ys.push_back(m.y);
    moved.push_back(std::hypot(m.x, m.y));
  }
  if (moved.size() < 3 || median_of(moved) >= still) return false;
  return dist(own, median_point(xs, ys)) > slide;
}

bool MarkerTracker::surrounded(size_t i) const {
  // Marker i at least half a spacing inside the box of its wide neighbours' reference positions.
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (int j : wide_neighbours_[i]) {
    const cv::Point2f& p = reference_[static_cast<size_t>(j)];
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const cv::Point2f c = reference_[i];
  const float m = 0.5f * spacing_;
  return c.x >= x0 + m && c.x <= x1 - m && c.y >= y0 + m && c.y <= y1 - m;
}

bool MarkerTracker::moves_with_gel(size_t i) const {
  // Track i's step this frame within keep_step_fraction spacings of the fit of its tracked neighbours' steps.
  // Only measured steps count: a marker filled (or counted lost and placed at its neighbours' fit) in the last
  // frame has the error of that estimate as its "step" when found again, up to 10 px where the field is steeper
  // than the fit (a thin edge pressed into the gel), and a few such neighbours made a correct, still track there
  // look as if it left the gel.
  if (!was_tracked_[i]) return false;
  std::vector<uint8_t> stepped(tracked_.size());
  for (size_t j = 0; j < stepped.size(); ++j) stepped[j] = tracked_[j] && was_tracked_[j];
  std::vector<cv::Point2f> pts, vals;
  gather(options_.quadratic_fits ? wide_neighbours_[i] : neighbours_[i], stepped, reference_, positions_, previous_,
         pts, vals);
  if (pts.size() < 4) return false;
  cv::Point2f step_fit;
  local_fit_at(reference_[i], pts, vals, spacing_, step_fit);
  return dist(positions_[i] - previous_[i], step_fit) < options_.keep_step_fraction * spacing_;
}

MarkerTracker::Verdict MarkerTracker::verify_lost(const cv::Mat& grey, size_t i, cv::Point2f fit, bool smooth) {
  // Track i is far off its neighbours' fit. Off a still patch, with a step this frame that agrees with its
  // neighbours' steps, it moves with the gel: a marker in a field steeper than the fit (a twist along an edge), or
  // clutter sliding with the scene about as fast. Where the fit puts it, a marker that no neighbour holds: the
  // track had left it (for scene clutter): moved there; but a track that moves with the gel moves only if that
  // blob is the better marker (higher correlation with the marker's disc than the track's own blob): in a steep
  // twist the fit can be 6 px off and land on a dark spot of the scene. Otherwise kept if it moves with the gel,
  // else lost. smooth: off a still patch and moves_with_gel(i) (computed by the caller, which may know it).
  const float search = std::max(1.f, options_.search_fraction * spacing_);
  const auto d = detector_.refine(grey, fit, search, radius_);
  if (d && dist(d->position, fit) <= search && dist(d->position, positions_[i]) > 0.25f * spacing_) {
    bool free = !held_by(wide_neighbours_[i], tracked_, positions_, d->position, 0.5f * spacing_);
    if (free && smooth) {
      const auto own = detector_.refine(grey, positions_[i], 1.f, radius_);
      free = !own || d->score > own->score;
    }
    if (free) {
      positions_[i] = d->position;
      previous_[i] = d->position;
      score_[i] = d->score;
      return Verdict::Refound;
    }
  }
  return smooth ? Verdict::Kept : Verdict::Lost;
}

int MarkerTracker::check_consistency(const cv::Mat& grey) {
  const size_t n = reference_.size();
  field_positions_ = positions_;
  lost_ = 0;
  checks_.assign(n, {});
  for (size_t i = 0; i < n; ++i) {
    if (!tracked_[i]) checks_[i].check = MarkerCheck::Filled;
  }
  if (options_.outlier_px <= 0) return 0;
  const float floor = options_.outlier_px * static_cast<float>(image_size_.width) / 640.f;
  std::vector<float> resid(n, 0.f);
  std::vector<cv::Point2f> fit(n);
  std::vector<uint8_t> has_fit(n, 0);
  std::vector<cv::Point2f> pts, vals;
  // Local fit (quadratic over the wider neighbourhood, else affine) of the displacements of the neighbours
  // marked in `use`, evaluated at marker i; false if fewer than 4 of them.
  const auto fit_at = [&](size_t i, std::span<const uint8_t> use, cv::Point2f& out) {
    gather(options_.quadratic_fits ? wide_neighbours_[i] : neighbours_[i], use, reference_, positions_, reference_, pts,
           vals);
    if (pts.size() < 4) return false;
    cv::Point2f a;
    local_fit_at(reference_[i], pts, vals, spacing_, a);
    out = reference_[i] + a;
    return true;
  };
  std::vector<uint8_t> strong = tracked_;
  for (size_t i = 0; i < n && i < weak_.size(); ++i) strong[i] = strong[i] && !weak_[i];
  for (size_t i = 0; i < n; ++i) {
    if (!fit_at(i, strong, fit[i])) continue;
    has_fit[i] = 1;
    resid[i] = dist(positions_[i], fit[i]);
  }
  int outliers = 0, lost = 0;
  std::vector<float> local;
  const float leave_out_px = 1.5f * static_cast<float>(image_size_.width) / 640.f;
  // Only where the gel around i is still (its tracked neighbours moved less than the leave-out threshold, in
  // median): on a pressed or sliding patch a marker may depart from its neighbours legitimately (steep field).
  std::vector<float> moved;
  const auto still_around = [&](size_t i) {
    moved.clear();
    for (int j : neighbours_[i]) {
      const auto uj = static_cast<size_t>(j);
      if (tracked_[uj]) moved.push_back(dist(positions_[uj], reference_[uj]));
    }
    return moved.size() >= 3 && median_of(moved) < leave_out_px;
  };
  std::vector<uint8_t> mask = tracked_;  // tracked_ as the fits above saw it, with the marker under test left out
  // Tracks far off their fit that move with at least coherent_neighbours of their nearest (as tracked in this frame,
  // before the check moves any): a band of markers under a rolling or pressed edge, which the fit does not follow.
  const std::vector<cv::Point2f> found = positions_;
  const float coherent_px = options_.coherent_px * static_cast<float>(image_size_.width) / 640.f;
  const auto coherent = [&](size_t i) {
    if (options_.coherent_neighbours <= 0) return false;
    const int with =
        displaced_like(wide_neighbours_[i], mask, reference_, found, found[i] - reference_[i], coherent_px);
    // A band marker kept for this in the last frame needs one: its band erodes from the ends otherwise (an end, lost,
    // is not found again off the fit, and leaves its band neighbour with one).
    return with >= (banded_[i] ? 1 : options_.coherent_neighbours);
  };
  std::vector<uint8_t> banded(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!tracked_[i] || !has_fit[i]) continue;
    local.clear();
    for (int j : neighbours_[i]) {
      if (has_fit[static_cast<size_t>(j)]) local.push_back(resid[static_cast<size_t>(j)]);
    }
    float spread = local.empty() ? 0.f : median_of(local);
    if (resid[i] > std::max(floor, leave_out_px) && resid[i] <= std::max(floor, 3.f * spread) && still_around(i)) {
      // Far from its fit but within 3 spreads, on a still patch: a marker that has drifted onto scene clutter
      // inflates its own neighbours' residuals (each of their fits contains it), which then excuse it. Measure
      // the spread again with marker i left out of the neighbours' fits.
      mask[i] = 0;
      local.clear();
      for (int j : neighbours_[i]) {
        const auto uj = static_cast<size_t>(j);
        cv::Point2f f;
        if (has_fit[uj] && fit_at(uj, mask, f)) local.push_back(dist(positions_[uj], f));
      }
      mask[i] = 1;
      if (!local.empty()) spread = std::min(spread, median_of(local));
    }
    // Far off the fit but excused by its neighbours' spread (a steep field, or the track itself inflating their
    // residuals): if it does not move with the gel this frame (clutter sliding with the scene) and its neighbours
    // surround it (not an extrapolated fit at the lattice's border, which a twist's release at the image edge put
    // 9 px off a correct track), a free marker where the fit puts it takes the track over; nothing else changes
    // (lost only when not excused, as before).
    checks_[i].residual = resid[i];
    checks_[i].spread = spread;
    const bool far = resid[i] > options_.lost_fraction * spacing_;
    const bool slides = resid[i] > floor && slides_over_still_gel(i);
    const bool excused = resid[i] <= std::max(floor, 3.f * spread) && !slides;
    banded[i] = far && coherent(i);
    // Far off the fit of neighbours that straddle a crease, but displaced like those on one side of it, a clean disc:
    // the marker crossed the crease (see from_neighbours); the fit, not the track, is wrong there.
    const bool one_side =
        far && !slides && options_.neighbour_ncc > 0 && score_[i] >= options_.neighbour_ncc &&
        displaced_like(neighbours_[i], tracked_, reference_, positions_, positions_[i] - reference_[i],
                       std::max(1.f, options_.search_fraction * spacing_)) >= 2;
    if (one_side) {
      checks_[i].check = MarkerCheck::Kept;
      continue;
    }
    if (excused && far && options_.verify_lost && options_.keep_step_fraction > 0 && surrounded(i) &&
        !moves_with_gel(i) && verify_lost(grey, i, fit[i], false) == Verdict::Refound) {
      field_positions_[i] = positions_[i];
      checks_[i].check = MarkerCheck::Refound;
      continue;
    }
    if (excused && options_.excused_edge_px > 0 &&
        resid[i] > options_.excused_edge_px * static_cast<float>(image_size_.width) / 640.f &&
        edge_mismatch(i, detector_.refine(grey, positions_[i], 1.f, radius_))) {
      // Off its fit, excused by its neighbours' spread (a steep field), but its blob's edge radius is not its marker's:
      // a round spot of the scene the track has taken, which the spread of a twisting or pressed patch hides.
      field_positions_[i] = fit[i];
      ++outliers;
      checks_[i].check = MarkerCheck::Replaced;
      continue;
    }
    if (!excused && !far && !slides && options_.trusted_edge_radius > 0 && i < edge_r_.size() && edge_r_[i] > 0 &&
        !(options_.trusted_ncc > 0 && score_[i] >= options_.trusted_ncc)) {
      // Off its neighbours' fit and not a clean disc by its correlation, but its blob shows the marker's own edge: a
      // clean circle of the marker's radius (clutter that biases a track changes the edge it shows).
      const auto d = detector_.refine(grey, positions_[i], 1.f, radius_);
      if (d && clean_edge(*d) && std::abs(d->edge_radius - edge_r_[i]) <= options_.trusted_edge_radius * edge_r_[i]) {
        checks_[i].check = MarkerCheck::Trusted;
        continue;
      }
    }
    if (!excused && !far && !slides && options_.trusted_ncc > 0 && score_[i] >= options_.trusted_ncc &&
        !(i < edge_r_.size() && edge_r_[i] < 0)) {
      // Off its neighbours' fit, but a clean disc where it was found: the marker is measured, the fit is what
      // departs (beside a thin edge pressed into the gel the field changes by 7-12 px over one spacing, and correct
      // tracks correlating at 0.9-1.0, 0.02-0.3 px from their markers, were left to the spline). Clutter that biases
      // a marker lowers its correlation (0.6-0.7 seen for tracks 2 px off on a checkered box).
      checks_[i].check = MarkerCheck::Trusted;
      continue;
    }
    if (!excused) {
      field_positions_[i] = fit[i];
      ++outliers;
      checks_[i].check = MarkerCheck::Replaced;
      // Far off its neighbours' fit: the track has left its marker (clutter of the scene, a neighbour):
      // it is lost, estimated from the fit, and searched again there next frame.
      if (resid[i] > options_.lost_fraction * spacing_) {
        if (options_.verify_lost) {
          const bool smooth = options_.keep_step_fraction > 0 && !slides && !still_around(i) && moves_with_gel(i);
          const Verdict v = verify_lost(grey, i, fit[i], smooth);
          if (v == Verdict::Refound) {
            field_positions_[i] = positions_[i];
            checks_[i].check = MarkerCheck::Refound;
            continue;
          }
          if (v == Verdict::Kept && edge_mismatch(i, detector_.refine(grey, positions_[i], 1.f, radius_))) {
            // It would be kept (it moves with the gel), but its blob's edge is not the marker's (kept_edge_radius): a
            // dark dot of the scene moving about as fast; lost below, unless a band vouches for it.
          } else if (v == Verdict::Kept) {  // tracked, and measured: in the field as it is
            field_positions_[i] = positions_[i];
            --outliers;
            checks_[i].check = MarkerCheck::Kept;
            continue;
          }
        }
        if (!slides && score_[i] >= options_.trusted_ncc && banded[i]) {  // a band moving together: measured
          field_positions_[i] = positions_[i];
          --outliers;
          checks_[i].check = MarkerCheck::Kept;
          continue;
        }
        checks_[i].check = MarkerCheck::Lost;
        tracked_[i] = 0;
        positions_[i] = fit[i];
        previous_[i] = fit[i];
        ++lost;
      }
    }
  }
  // Tracks found by the relaxed tests only (relaxed_tracking) keep their identity; the clutter touching them may bias
  // their positions: they are left out of their neighbours' fits above, and, without relaxed_in_field, out of the field
  // (their neighbours' fit there).
  for (size_t i = 0; i < n && !options_.relaxed_in_field; ++i) {
    if (i < weak_.size() && weak_[i] && tracked_[i] && has_fit[i] && field_positions_[i] == positions_[i]) {
      field_positions_[i] = fit[i];
      ++outliers;
    }
  }
  lost_ = lost;
  banded_ = std::move(banded);
  return outliers;
}

int MarkerTracker::search_wide(const cv::Mat& grey) {
  // Untracked markers whose nearest neighbours are all tracked on a gel that moved: the marker may be far from
  // their fit (under a sharp tip it moved 25 px while they moved 3-6 px), out of the tracking's reach. Searched in
  // a disc of wide_fraction spacings about the fit (hill-climbs from the fit and from 8 points 0.45 spacings around
  // it); the only free blob there that correlates with the disc at wide_ncc is followed (its offset from the fit
  // carried to the next frame), and after wide_frames frames in a row it becomes the track.
  const size_t n = reference_.size();
  if (options_.wide_fraction <= 0 || options_.wide_frames < 1) return 0;
  leads_.resize(n);
  const float still_px = options_.adopt_still_px * static_cast<float>(image_size_.width) / 640.f;
  const float reach = options_.wide_fraction * spacing_;
  const float search = std::max(1.f, options_.search_fraction * spacing_);
  const float min_sep = 0.5f * spacing_;
  const float drift = 0.1f * spacing_;
  const float floor = options_.outlier_px * static_cast<float>(image_size_.width) / 640.f;
  const float bound = displacement_bound();
  std::vector<float> moved, resid;
  int taken = 0;
  for (size_t i = 0; i < n; ++i) {
    Lead& lead = leads_[i];
    if (tracked_[i]) {
      lead.hits = 0;
      continue;
    }
    moved.clear();
    resid.clear();
    bool all = true;
    for (int jj : neighbours_[i]) {
      const auto j = static_cast<size_t>(jj);
      all = all && tracked_[j];
      moved.push_back(dist(positions_[j], reference_[j]));
      resid.push_back(checks_[j].residual);
    }
    if (!all || moved.size() < 3 || median_of(moved) < still_px || !surrounded(i)) {
      lead.hits = 0;
      continue;
    }
    // As far off the fit as the consistency check excuses (3 x the neighbours' own residuals): a marker departs from
    // its neighbours' fit only where they depart from theirs (a steep field); elsewhere a blob far off is the scene.
    const float limit = std::min(reach, std::max(floor, 3.f * median_of(resid)));
    const cv::Point2f fit = positions_[i];  // filled from the neighbours, or placed at their fit by the check
    const auto good = [&](const std::optional<Detection>& d) {
      return d && d->score >= options_.wide_ncc && dist(d->position, fit) <= limit &&
             (bound <= 0 || dist(d->position, reference_[i]) <= bound) &&
             !held_by(wide_neighbours_[i], {}, positions_, d->position, min_sep);
    };
    bool found = false;
    if (lead.hits > 0) {
      const cv::Point2f expect = fit + lead.offset;
      const auto d = detector_.refine(grey, expect, search, radius_);
      if (good(d) && dist(d->position, expect) < drift) {
        lead.before = lead.at;
        lead.at = d->position;
        lead.offset = d->position - fit;
        lead.score = d->score;
        ++lead.hits;
        found = true;
      } else {
        lead.hits = 0;
      }
    }
    if (!found) {
      std::optional<Detection> only;
      int blobs = 0;
      for (int k = 0; k < 9 && blobs < 2; ++k) {
        const float a = static_cast<float>(k) * static_cast<float>(CV_PI) / 4.f;
        const cv::Point2f start = k == 8 ? fit : fit + 0.45f * spacing_ * cv::Point2f(std::cos(a), std::sin(a));
        auto d = detector_.refine(grey, start, search, radius_);
        if (!good(d) || (only && dist(only->position, d->position) < 0.25f * spacing_)) continue;
        only = d;
        ++blobs;
      }
      if (blobs != 1) continue;
      lead = {1, only->position, only->position, only->position - fit, only->score};
    }
    if (lead.hits < options_.wide_frames) continue;
    positions_[i] = lead.at;
    previous_[i] = lead.before;
    field_positions_[i] = lead.at;
    score_[i] = lead.score;
    tracked_[i] = 1;
    checks_[i].check = MarkerCheck::Wide;
    lead.hits = 0;
    ++taken;
  }
  return taken;
}

void MarkerTracker::track(const cv::Mat& grey) {
  const size_t n = reference_.size();
  std::vector<cv::Point2f> predicted(n), found(n);
  for (size_t i = 0; i < n; ++i) predicted[i] = positions_[i] + (positions_[i] - previous_[i]);
  std::vector<uint8_t> ok(n, 0), weak(n, 0);
  std::vector<float> score(n, 0.f);
  track_pass(grey, predicted, found, ok, score, weak);
  const std::vector<cv::Point2f> first = found;  // a weak detection stays weak only where no later pass moved it
  enforce_consistency(predicted, found, ok);
  if (std::count(ok.begin(), ok.end(), 1) > 0) grow(grey, predicted, found, ok, score);
  if (options_.neighbour_ncc > 0) from_neighbours(grey, found, ok, score);
  one_to_one(predicted, found, ok);
  int count = static_cast<int>(std::count(ok.begin(), ok.end(), 1));

  TrackingStatus status = TrackingStatus::Ok;
  std::string message;
  if (count < options_.reacquire_fraction * static_cast<float>(n)) {
    cv::Point2f shift;
    if (vote_shift(grey, predicted, shift) && std::hypot(shift.x, shift.y) > 1.f) {
      std::vector<cv::Point2f> shifted(n), found2(n);
      for (size_t i = 0; i < n; ++i) shifted[i] = predicted[i] + shift;
      std::vector<uint8_t> ok2(n, 0), weak2(n, 0);
      std::vector<float> score2(n, 0.f);
      track_pass(grey, shifted, found2, ok2, score2, weak2);
      enforce_consistency(shifted, found2, ok2);
      if (std::count(ok2.begin(), ok2.end(), 1) > 0) grow(grey, shifted, found2, ok2, score2);
      one_to_one(shifted, found2, ok2);
      const int count2 = static_cast<int>(std::count(ok2.begin(), ok2.end(), 1));
      if (count2 > count) {
        found = std::move(found2);
        ok = std::move(ok2);
        score = std::move(score2);
        count = count2;
        status = TrackingStatus::Jump;
        message = "marker set jumped by (" + std::to_string(shift.x) + ", " + std::to_string(shift.y) + ") px";
      }
    }
  }
  const float bound = displacement_bound();
  for (size_t i = 0; i < n && bound > 0; ++i) {
    if (ok[i] && dist(found[i], reference_[i]) > bound) {
      ok[i] = 0;
      --count;
    }
  }
  stats_ = TrackingStats{};
  stats_.expected = static_cast<int>(n);
  if (count < options_.covered_fraction * static_cast<float>(n)) {
    // Covered (or a scene that hides the markers): hold everything, search again next frame.
    previous_ = positions_;
    std::fill(tracked_.begin(), tracked_.end(), 0);
    remember();
    checks_.assign(n, {MarkerCheck::Filled, 0.f, 0.f});
    // field_positions_ kept as they were: the last field is held.
    stats_.status = TrackingStatus::Covered;
    stats_.tracked = count;
    stats_.filled = static_cast<int>(n);
    stats_.message = "only " + std::to_string(count) + " of " + std::to_string(n) + " markers visible";
    return;
  }
  std::vector<float> steps;
  for (size_t i = 0; i < n; ++i) {
    if (ok[i]) steps.push_back(dist(found[i], positions_[i]));
  }
  stats_.median_step = median_of(steps);
  if (status == TrackingStatus::Ok && stats_.median_step > options_.jump_fraction * spacing_) {
    status = TrackingStatus::Jump;
    message = "median marker step " + std::to_string(stats_.median_step) + " px";
  }
  weak_.assign(n, 0);
  if (status != TrackingStatus::Jump)
    for (size_t i = 0; i < n; ++i) weak_[i] = weak[i] && ok[i] && found[i] == first[i];
  fill(found, ok);
  score_ = std::move(score);
  if (status == TrackingStatus::Jump) previous_ = positions_;  // a jump is no velocity to extrapolate
  stats_.outliers = check_consistency(grey);
  const int wide = status == TrackingStatus::Ok ? search_wide(grey) : 0;
  stats_.status = status;
  stats_.message = std::move(message);
  stats_.tracked = count - lost_ + wide;
  stats_.filled = static_cast<int>(n) - stats_.tracked;
  if (status == TrackingStatus::Ok && options_.repair_frames > 0) repair_references(grey);
  if (status == TrackingStatus::Ok && !holes_.empty()) adopt(grey);
  remember();
}

void MarkerTracker::repair_references(const cv::Mat& grey) {
  // Where the gel around a marker stands (its measured neighbours' displacements within repair_still_px, in median),
  // the marker's own displacement beyond theirs is its reference's error, or clutter biasing it now: a clean edge
  // circle and the same offset over repair_frames frames tell the first.
  const size_t n = reference_.size();
  const float k = static_cast<float>(image_size_.width) / 640.f;
  const float still = options_.repair_still_px * k, off = options_.repair_px * k;
  repair_.resize(n);
  const auto measured = [&](size_t j) {
    const MarkerCheck c = checks_[j].check;
    return tracked_[j] && field_positions_[j] == positions_[j] &&
           (c == MarkerCheck::Tracked || c == MarkerCheck::Trusted);
  };
  std::vector<float> xs, ys, mags;
  bool changed = false;
  for (size_t i = 0; i < n; ++i) {
    Repair& r = repair_[i];
    const MarkerCheck c = checks_[i].check;
    bool stands_off = false;
    cv::Point2f o(0, 0);
    if (tracked_[i] && was_tracked_[i] && dist(positions_[i], previous_[i]) < still &&
        (c == MarkerCheck::Tracked || c == MarkerCheck::Trusted || c == MarkerCheck::Replaced)) {
      xs.clear();
      ys.clear();
      mags.clear();
      for (int jj : neighbours_[i]) {
        const auto j = static_cast<size_t>(jj);
        if (!measured(j)) continue;
        const cv::Point2f d = positions_[j] - reference_[j];
        mags.push_back(std::hypot(d.x, d.y));
        xs.push_back(d.x);
        ys.push_back(d.y);
      }
      if (mags.size() >= 4 && median_of(mags) <= still) {
        o = positions_[i] - reference_[i] - median_point(xs, ys);
        const float m = std::hypot(o.x, o.y);
        stands_off = m >= off && m < options_.lost_fraction * spacing_ && (r.frames == 0 || dist(o, r.first) <= still);
      }
    }
    if (!stands_off) {
      r = {};
      continue;
    }
    if (r.frames == 0) r.first = o;
    ++r.frames;
    r.sum += o;
    if (r.frames < options_.repair_frames) continue;
    const auto d = detector_.refine(grey, positions_[i], 1.f, radius_);
    if (!d || !clean_edge(*d)) continue;  // clutter beside it: wait (the run goes on)
    // A reference off its marker's rest position is off its lattice site too: the repaired one must come nearer the
    // site (a track drifting onto a round spot of the scene beside its marker leaves it).
    const cv::Point2f to = reference_[i] + r.sum * (1.f / static_cast<float>(r.frames));
    const auto site = site_of(reference_[i], i);
    if (!site || dist(to, *site) > options_.lattice_fraction * spacing_ ||
        dist(to, *site) > dist(reference_[i], *site)) {
      r = {};
      continue;
    }
    reference_[i] = to;
    if (i < edge_r_.size() && edge_r_[i] != 0) edge_r_[i] = d->edge_radius;  // measured (kept_edge_radius): now known
    r = {};
    changed = true;
  }
  if (changed) ++marker_set_version_;
}

}  // namespace tactile::tracking
