#include "tactile/tracking/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
float dist(cv::Point2f a, cv::Point2f b) { return std::hypot(a.x - b.x, a.y - b.y); }

float median_of(std::vector<float> v) {
  if (v.empty()) return 0.f;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

cv::Point2f median_vector(const std::vector<cv::Point2f>& v) {
  std::vector<float> xs, ys;
  for (const auto& p : v) xs.push_back(p.x), ys.push_back(p.y);
  return {median_of(xs), median_of(ys)};
}
}  // namespace

void LatticeOptions::validate() const {
  const auto bad = [](const std::string& w) { throw InvalidInput("lattice options: " + w); };
  if (!(min_separation > 0.f && min_separation < 1.f)) bad("min_separation must be in (0, 1)");
  if (!(neighbour_low > 0.f && neighbour_high > neighbour_low && neighbour_high < 4.f)) {
    bad("neighbour_low / neighbour_high must satisfy 0 < low < high < 4");
  }
  if (min_neighbours < 0 || min_neighbours > 6) bad("min_neighbours " + std::to_string(min_neighbours) + " not 0..6");
  if (!(completion_reach > 0.f && completion_reach < 1.f)) bad("completion_reach must be in (0, 1)");
}

float median_spacing(const std::vector<cv::Point2f>& p) {
  if (p.size() < 2) return 0.f;
  std::vector<float> nn;
  nn.reserve(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    float best = 1e30f;
    for (size_t j = 0; j < p.size(); ++j) {
      if (i != j) best = std::min(best, dist(p[i], p[j]));
    }
    nn.push_back(best);
  }
  return median_of(nn);
}

namespace {
// Rows of equal steps count between these multiples of the local spacing (a lattice step, or a diagonal one).
constexpr float kRowLow = 0.85f, kRowHigh = 1.6f;

// The shortest step (within min_step..max_step) of a row of three points at equal steps that p[i] is in (the middle or
// an end) among its nearest neighbours, 0 if none: the steps agree within 15 % and the middle one lies within 12 % of
// a step of the others' midpoint. The bounds keep out the half diagonals of a square lattice (a spot at the centre of
// a cell is the midpoint of two diagonal markers).
float equal_step(const std::vector<cv::Point2f>& p, size_t i, float min_step, float max_step) {
  constexpr size_t kNear = 8;
  std::vector<std::pair<float, size_t>> near;
  for (size_t j = 0; j < p.size(); ++j) {
    if (j != i) near.emplace_back(dist(p[i], p[j]), j);
  }
  const size_t k = std::min(kNear, near.size());
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
  float best = 0.f;
  const auto equal = [&](cv::Point2f a, cv::Point2f mid, cv::Point2f b) {
    const float da = dist(a, mid), db = dist(b, mid);
    if (std::abs(da - db) <= 0.15f * std::max(da, db) && dist(0.5f * (a + b), mid) <= 0.12f * 0.5f * (da + db)) {
      const float step = 0.5f * (da + db);
      if (step >= min_step && step <= max_step && (best == 0.f || step < best)) best = step;
    }
  };
  for (size_t a = 0; a < k; ++a) {
    const cv::Point2f pa = p[near[a].second];
    for (size_t b = a + 1; b < k; ++b) {
      const cv::Point2f pb = p[near[b].second];
      equal(pa, p[i], pb);
      equal(p[i], pa, pb);
      equal(p[i], pb, pa);
    }
  }
  return best;
}
}  // namespace

float lattice_step(const std::vector<cv::Point2f>& p, const std::vector<float>& w) {
  constexpr size_t kNear = 10;
  std::vector<std::pair<float, float>> steps;  // step, weight
  std::vector<std::pair<float, size_t>> near;
  for (size_t i = 0; i < p.size(); ++i) {
    near.clear();
    for (size_t j = 0; j < p.size(); ++j) {
      if (j != i) near.emplace_back(dist(p[i], p[j]), j);
    }
    const size_t k = std::min(kNear, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    float best = 0.f;
    for (size_t a = 0; a < k; ++a) {
      for (size_t b = a + 1; b < k; ++b) {
        const float da = near[a].first, db = near[b].first;
        if (std::abs(da - db) > 0.15f * std::max(da, db)) continue;
        const cv::Point2f mid = 0.5f * (p[near[a].second] + p[near[b].second]);
        if (dist(mid, p[i]) > 0.12f * 0.5f * (da + db)) continue;
        const float s = 0.5f * (da + db);
        if (best == 0.f || s < best) best = s;
      }
    }
    if (best > 0.f) steps.emplace_back(best, i < w.size() ? w[i] : 1.f);
  }
  if (steps.empty()) return 0.f;
  std::sort(steps.begin(), steps.end());
  double total = 0, acc = 0;
  for (const auto& e : steps) total += e.second;
  for (const auto& e : steps) {
    acc += e.second;
    if (acc >= total / 2) return e.first;
  }
  return steps.back().first;
}

LatticeShape measure_lattice(const std::vector<cv::Point2f>& p, float min_order) {
  LatticeShape s;
  s.spacing = median_spacing(p);
  if (p.size() < 5) return s;
  // Per point, the directions to its neighbours within 1.25 x its nearest-neighbour distance; a square lattice
  // repeats them every 90 degrees (4 theta agree), a hexagonal one every 60 (6 theta agree).
  double c4 = 0, s4 = 0, c6 = 0, s6 = 0;
  std::vector<float> r4, r6;
  std::vector<std::vector<cv::Point2f>> vecs(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    float nn = 1e30f;
    for (size_t j = 0; j < p.size(); ++j) {
      if (i != j) nn = std::min(nn, dist(p[i], p[j]));
    }
    for (size_t j = 0; j < p.size(); ++j) {
      if (i != j && dist(p[i], p[j]) <= 1.25f * nn) vecs[i].push_back(p[j] - p[i]);
    }
    if (vecs[i].size() < 3) continue;
    double a4 = 0, b4 = 0, a6 = 0, b6 = 0;
    for (const auto& v : vecs[i]) {
      const double th = std::atan2(v.y, v.x);
      a4 += std::cos(4 * th), b4 += std::sin(4 * th), a6 += std::cos(6 * th), b6 += std::sin(6 * th);
    }
    const auto n = static_cast<double>(vecs[i].size());
    r4.push_back(static_cast<float>(std::hypot(a4, b4) / n));
    r6.push_back(static_cast<float>(std::hypot(a6, b6) / n));
    c4 += a4, s4 += b4, c6 += a6, s6 += b6;
  }
  if (r4.size() < 3) return s;
  const float o4 = median_of(r4), o6 = median_of(r6);
  const bool square = o4 >= o6;
  s.order = square ? o4 : o6;
  if (s.order < min_order) return s;
  s.kind = square ? LatticeKind::Square : LatticeKind::Hexagonal;
  const int fold = square ? 4 : 6;
  const double phi = square ? std::atan2(s4, c4) / 4 : std::atan2(s6, c6) / 6;  // one lattice direction
  const double step = 2 * std::numbers::pi / fold;
  // The direction nearest +x among phi + k step is the first basis vector, the next one counter-clockwise on screen
  // (towards +y) the second.
  double a0 = phi;
  while (a0 > step / 2) a0 -= step;
  while (a0 <= -step / 2) a0 += step;
  for (int b = 0; b < 2; ++b) {
    const double a = a0 + b * step;
    std::vector<cv::Point2f> along;
    for (const auto& vs : vecs) {
      for (const auto& v : vs) {
        double d = std::atan2(v.y, v.x) - a;
        while (d > std::numbers::pi) d -= 2 * std::numbers::pi;
        while (d <= -std::numbers::pi) d += 2 * std::numbers::pi;
        if (std::abs(d) <= step / 2 * 0.6) along.push_back(v);
      }
    }
    if (!along.empty()) s.basis[static_cast<size_t>(b)] = median_vector(along);
  }
  return s;
}

std::vector<SiteFit> site_fits(const std::vector<cv::Point2f>& p, const std::array<cv::Point2f, 2>& b,
                               const SpacingAt& spacing_at) {
  std::vector<SiteFit> out(p.size());
  const float det = b[0].x * b[1].y - b[0].y * b[1].x;
  if (std::abs(det) < 1e-6f) return out;
  const float i00 = b[1].y / det, i01 = -b[1].x / det, i10 = -b[0].y / det, i11 = b[0].x / det;
  std::vector<float> xs, ys, ds, fr;
  for (size_t i = 0; i < p.size(); ++i) {
    const float reach = 1.6f * spacing_at(p[i]);
    xs.clear();
    ys.clear();
    fr.clear();
    for (size_t j = 0; j < p.size(); ++j) {
      const cv::Point2f d = p[i] - p[j];
      if (j == i || std::hypot(d.x, d.y) > reach) continue;
      const float fu = i00 * d.x + i01 * d.y, fv = i10 * d.x + i11 * d.y;
      const float u = std::round(fu), v = std::round(fv);
      if ((u == 0.f && v == 0.f) || std::abs(u) > 2.f || std::abs(v) > 2.f) continue;
      const cv::Point2f q = p[j] + u * b[0] + v * b[1];
      xs.push_back(q.x), ys.push_back(q.y);
      fr.push_back(std::max(std::abs(fu - u), std::abs(fv - v)));
    }
    SiteFit& f = out[i];
    f.votes = static_cast<int>(xs.size());
    if (xs.empty()) continue;
    std::vector<float> xm = xs, ym = ys;
    f.site = {median_of(xm), median_of(ym)};
    f.residual = dist(p[i], f.site);
    ds.clear();
    for (size_t k = 0; k < xs.size(); ++k) ds.push_back(dist({xs[k], ys[k]}, f.site));
    f.agreement = median_of(ds);
    f.between = median_of(fr);
  }
  return out;
}

std::vector<size_t> select_on_lattice(const std::vector<Candidate>& c, const SpacingAt& spacing_at,
                                      const LatticeOptions& o, const std::array<cv::Point2f, 2>* basis) {
  o.validate();
  std::vector<size_t> order(c.size());
  for (size_t i = 0; i < c.size(); ++i) order[i] = i;
  // Of two candidates closer than a lattice allows, the one on its lattice site wins (with a basis), then the one in
  // a row of equal steps, then the more marker-like: a dark dot of the scene beside a marker may correlate better
  // with a disc, but it is on no site and no row of the lattice.
  std::vector<cv::Point2f> all;
  for (const auto& k : c) all.push_back(k.detection.position);
  std::vector<uint8_t> in_row(c.size(), 0), on_site(c.size(), 0), off_site(c.size(), 0);
  for (size_t i = 0; i < c.size(); ++i) {
    const float si = spacing_at(all[i]);
    in_row[i] = equal_step(all, i, kRowLow * si, kRowHigh * si) > 0.f;
  }
  if (basis && o.site_fraction > 0.f) {
    const auto fits = site_fits(all, *basis, spacing_at);
    for (size_t i = 0; i < c.size(); ++i) {
      const float si = spacing_at(all[i]);
      const bool sure = fits[i].votes >= 3 && fits[i].agreement <= 0.5f * o.site_fraction * si;
      on_site[i] = sure && fits[i].residual <= 0.5f * o.site_fraction * si;
      off_site[i] = (sure && fits[i].residual > o.site_fraction * si) ||
                    (o.max_between > 0.f && !in_row[i] && fits[i].votes >= 3 && fits[i].between > o.max_between);
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (on_site[a] != on_site[b]) return on_site[a] > on_site[b];
    if (in_row[a] != in_row[b]) return in_row[a] > in_row[b];
    return c[a].quality() > c[b].quality();
  });
  std::vector<size_t> kept;
  std::vector<float> local;  // spacing at each kept one
  for (size_t i : order) {
    const cv::Point2f p = c[i].detection.position;
    const float si = spacing_at(p);
    bool clash = false;
    for (size_t k = 0; k < kept.size() && !clash; ++k) {
      clash = dist(p, c[kept[k]].detection.position) < o.min_separation * std::min(si, local[k]);
    }
    if (!clash && !off_site[i]) kept.push_back(i), local.push_back(si);
  }
  // Off the lattice: a spot squeezed beside a marker that is part of a row of equal steps (closer than squeeze x that
  // step) but itself in no row, column or diagonal of equal steps is a spot of the scene between markers. (The step
  // measured there, not the model's spacing: a dome's perspective changes it.)
  if (o.squeeze > 0.f) {
    std::vector<cv::Point2f> pos;
    for (size_t i : kept) pos.push_back(c[i].detection.position);
    std::vector<float> step(kept.size());
    for (size_t k = 0; k < kept.size(); ++k) step[k] = equal_step(pos, k, kRowLow * local[k], kRowHigh * local[k]);
    std::vector<size_t> next;
    std::vector<float> next_local;
    for (size_t k = 0; k < kept.size(); ++k) {
      bool squeezed = false;
      if (step[k] == 0.f) {
        for (size_t m = 0; m < kept.size() && !squeezed; ++m) {
          squeezed = m != k && step[m] > 0.f && dist(pos[k], pos[m]) < o.squeeze * step[m];
        }
      }
      if (!squeezed) next.push_back(kept[k]), next_local.push_back(local[k]);
    }
    kept.swap(next);
    local.swap(next_local);
  }
  // Neighbour support, repeated: removing an isolated spot can isolate another.
  for (bool changed = true; changed && o.min_neighbours > 0;) {
    changed = false;
    std::vector<size_t> next;
    std::vector<float> next_local;
    for (size_t k = 0; k < kept.size(); ++k) {
      const cv::Point2f p = c[kept[k]].detection.position;
      int n = 0;
      for (size_t m = 0; m < kept.size(); ++m) {
        if (m == k) continue;
        const float d = dist(p, c[kept[m]].detection.position);
        const float s = std::min(local[k], local[m]);
        const float hi = std::max(local[k], local[m]);
        n += d >= o.neighbour_low * s && d <= o.neighbour_high * hi;
      }
      if (n >= o.min_neighbours) {
        next.push_back(kept[k]), next_local.push_back(local[k]);
      } else {
        changed = true;
      }
    }
    kept.swap(next);
    local.swap(next_local);
  }
  return kept;
}

std::vector<cv::Point2f> missing_sites(const std::vector<cv::Point2f>& m, const SpacingAt& spacing_at, cv::Size image,
                                       float margin, const LatticeOptions& o) {
  o.validate();
  std::vector<cv::Point2f> sites;
  std::vector<float> local(m.size());
  for (size_t i = 0; i < m.size(); ++i) local[i] = spacing_at(m[i]);
  for (size_t i = 0; i < m.size(); ++i) {
    for (size_t j = 0; j < m.size(); ++j) {
      if (i == j) continue;
      const float d = dist(m[i], m[j]);
      if (d < o.neighbour_low * std::min(local[i], local[j]) || d > 1.3f * std::max(local[i], local[j])) continue;
      // The step mirrored, scaled by how the local spacing changes towards the site (perspective).
      const cv::Point2f naive = m[i] - (m[j] - m[i]);
      const cv::Point2f site = m[i] - (m[j] - m[i]) * (spacing_at(naive) / std::max(1e-3f, local[i]));
      if (site.x < margin || site.y < margin || site.x > static_cast<float>(image.width) - 1.f - margin ||
          site.y > static_cast<float>(image.height) - 1.f - margin) {
        continue;
      }
      const float s = spacing_at(site);
      bool taken = false;
      for (size_t k = 0; k < m.size() && !taken; ++k) taken = dist(site, m[k]) < o.min_separation * s;
      for (size_t k = 0; k < sites.size() && !taken; ++k) taken = dist(site, sites[k]) < o.min_separation * s;
      if (!taken) sites.push_back(site);
    }
  }
  return sites;
}

}  // namespace tactile::tracking
