// Diagnostic (run by hand: bin/diag_tracking [320|640] [episodes per class] [slip]): where the tracking
// pipeline's errors come from on simulated episodes, against the simulator's ground truth. Environment:
// DIAG_RENDER=clean|flat|worst, DIAG_NOISE=sigma change the rendering; DIAG_FIT, DIAG_POLISH, DIAG_MIN_NCC,
// DIAG_GATE, DIAG_LOST, DIAG_SEARCH, DIAG_OUTLIER, DIAG_QUAD, DIAG_COMPLETE, DIAG_LATTICE, DIAG_KEEPSTEP, DIAG_NBNCC, DIAG_ADOPT_STILL,
// DIAG_REFMOTION, DIAG_REFMISS, DIAG_ADOPT_FAST, DIAG_ADOPT_FAST_PX
// the detector's and tracker's options, DIAG_SMOOTH the interpolation's smoothing; DIAG_CLASS=name one event class, DIAG_SEED=s one episode; DIAG_TRACE=1 prints every frame's
// status and counts, DIAG_SPURIOUS=1 the reference markers (and adopted ones) that stand for no true marker,
// DIAG_EPISODE_SEED=s (with DIAG_CLASS) runs that class's episode of seed s (e.g. bench_tracking's 701..706),
// DIAG_HELD_OUT=1 on the held-out objects;
// DIAG_OFF=px the tracked markers more than px off their true marker, per frame; DIAG_REFERR=1 the reference markers
// off their true rest position at each episode's end; DIAG_NOTREF=1 the visible true markers never in the reference;
// DIAG_DISPERR=px the tracks in the field whose displacement is more than px off, by marker; DIAG_REPAIR,
// DIAG_REPAIR_PX, DIAG_REPAIR_STILL, DIAG_SLIDE, DIAG_EXCUSED_EDGE, DIAG_MAXDISP set the reference repair, adopt_slide_fraction,
// max_displacement_fraction and
// excused_edge_px. Always printed: the tracked marker-frames by their check (displacement errors of the track and of
// its field position).
//  - reference: true visible markers missing from it, spurious reference markers;
//  - tracked % of visible, broken down by why a visible marker was not tracked;
//  - position error by condition (clutter around the dot, object behind it, seen fraction), bias vs noise;
//  - swaps (a track more than half a spacing from its marker): where and why;
//  - field RMSE split into the part the position errors make and the part the missing markers make.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <array>
#include <functional>
#include <map>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../../unit/tracking/sim_eval.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/interpolate.hpp"
#include "tactile/tracking/pipeline.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
// An option from the environment, if set (DIAG_* switches): numbers as written, flags as integers (0 off).
void env_option(const char* name, float& x) {
  if (const char* v = std::getenv(name)) x = static_cast<float>(std::atof(v));
}
void env_option(const char* name, double& x) {
  if (const char* v = std::getenv(name)) x = std::atof(v);
}
void env_option(const char* name, int& x) {
  if (const char* v = std::getenv(name)) x = std::atoi(v);
}
void env_option(const char* name, bool& x) {
  if (const char* v = std::getenv(name)) x = std::atoi(v) != 0;
}
struct Bin {
  std::vector<float> e;
  long visible = 0, tracked = 0;
  double median() const {
    if (e.empty()) return NAN;
    auto v = e;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  double pct(double q) const {
    if (e.empty()) return NAN;
    auto v = e;
    const auto k = static_cast<long>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<size_t>(k)];
  }
};
void print_bin(const char* name, const Bin& b, long total_visible) {
  std::printf("  %-34s visible %7ld (%5.1f %%) tracked %6.2f %%  n_err %7zu median %.3f p90 %.3f p99 %.3f\n", name,
              b.visible, 100.0 * static_cast<double>(b.visible) / static_cast<double>(std::max(1L, total_visible)),
              100.0 * static_cast<double>(b.tracked) / static_cast<double>(std::max(1L, b.visible)), b.e.size(),
              b.median(), b.pct(0.9), b.pct(0.99));
}

// Field RMSE broken down (against the field of the true markers, the acceptance test's truth): the pipeline's field,
// then cumulatively with each kind of reference marker set to its true displacement, so each step's fall is what
// that kind costs: tracks more than 1 px (x width/640) off their marker (following the scene, bias near clutter),
// the remaining position noise of tracked markers, tracked markers replaced by the consistency check, filled
// (untracked) markers, spurious reference markers (removed); what remains is the markers missing from the
// reference. Every stage split by cells inside / outside the hull of the reference markers (extrapolated).
constexpr int kStages = 7;
const char* const kStageName[kStages] = {
    "pipeline field", "+ tracks > 1 px off set true", "+ tracked: true reference", "+ all tracked set true", "+ replaced (outlier) set true",
    "+ filled set true", "+ spurious removed"};
struct EpisodeFields {
  uint64_t version = 0;
  FieldInterpolator all, matched, truth;  // the tracker's reference (all, matched markers); the true markers
  std::vector<uint8_t> outside;  // per cell: outside the hull of the reference markers
  double se[kStages] = {};
  long cells = 0;
  float worst_cell = 0;
  int worst_cell_rc = -1, worst_cell_frame = -1;
  int lost_run_max = 0;
  std::vector<int> untracked_run;  // per reference marker, frames in a row untracked
  std::vector<int> not_in_ref;     // per true marker, scored frames it was visible and not in the reference
};
struct FieldBreakdown {
  double se[kStages][2] = {};  // [stage][inside, outside]
  long cells[2] = {};
  double se_border_ring = 0, se_inner = 0, floor_se = 0;
  long cells_border_ring = 0, cells_inner = 0;
  std::map<std::string, std::array<double, kStages>> class_se;
  std::map<std::string, long> class_cells;
  std::vector<double> frame_se;
  struct Ep {
    double se[kStages];
    long cells;
    std::string cls;
    uint64_t seed;
    float worst_cell;
    int rc, frame;
  };
  std::vector<Ep> episodes;
  // Coverage: visible true markers not tracked.
  long vis = 0, nr = 0, nr_lattice_border = 0, nr_dark_at_ref = 0, nr_invisible_at_ref = 0, nr_grid_side = 0;
  long probe_markers = 0, probe_not_found = 0, probe_misses = 0, probe_moved = 0, probe_steady = 0;
  // Why visible true markers are missing from the reference: each is followed through the reference frames the
  // way the tracker follows its candidates (relaxed refine from the true position in frame 0).
  void probe_reference(const sim::Episode& ep, const MarkerTracker& tr, const std::vector<int>& match, int lead_in) {
    std::vector<uint8_t> in_ref(ep.truth.front().marker_px.size(), 0);
    for (int m : match)
      if (m >= 0) in_ref[static_cast<size_t>(m)] = 1;
    const float spacing = tr.spacing(), radius = tr.marker_radius();
    const float search = std::max(1.f, 0.25f * spacing);
    const auto& t0 = ep.truth.front();
    for (size_t j = 0; j < in_ref.size(); ++j) {
      if (in_ref[j] || !t0.marker_visible[j]) continue;
      ++probe_markers;
      std::vector<cv::Point2f> h;
      int misses = 0;
      cv::Point2f at = t0.marker_px[j];
      for (int g = 0; g < lead_in; ++g) {
        auto d = tr.detector().refine(ep.images[static_cast<size_t>(g)], at, search, radius, true);
        if (d && std::hypot(d->position.x - ep.truth[static_cast<size_t>(g)].marker_px[j].x,
                            d->position.y - ep.truth[static_cast<size_t>(g)].marker_px[j].y) < 0.3f * spacing) {
          h.push_back(d->position);
          at = d->position;
        } else {
          ++misses;
          if (g == 0) break;
        }
      }
      if (h.empty()) {
        ++probe_not_found;
        continue;
      }
      if (misses > static_cast<int>(0.3f * static_cast<float>(lead_in))) {
        ++probe_misses;
        continue;
      }
      cv::Point2f mean(0, 0);
      for (const auto& q : h) mean += q;
      mean *= 1.f / static_cast<float>(h.size());
      float dev = 0;
      for (const auto& q : h) dev = std::max(dev, std::hypot(q.x - mean.x, q.y - mean.y));
      (dev > 1.f ? probe_moved : probe_steady)++;
    }
  }
  long lost = 0, lost_on_object = 0, lost_dark = 0, lost_long = 0, lost_run1 = 0, lost_filled_by_check = 0;

  void frame(EpisodeFields& ef, const sim::FrameTruth& t, const MarkerTracker& tr, const std::vector<int>& match,
             const Field& field, const Field& truth, int f, int lead_in, const sim::Episode& ep) {
    const auto ref = tr.reference();
    const auto pos = tr.positions();
    const auto fpos = tr.field_positions();
    const auto trk = tr.tracked();
    const size_t n = ref.size();
    const GridSpec grid = GridSpec::from_bounds(field.bounds, field.rows, field.cols);
    const float k640 = static_cast<float>(tr.image_size().width) / 640.f;
    if (ef.version != tr.marker_set_version()) {
      ef.version = tr.marker_set_version();
      ef.all = FieldInterpolator(ref, {}, grid);
      std::vector<uint8_t> m(n);
      for (size_t i = 0; i < n; ++i) m[i] = match[i] >= 0;
      ef.matched = FieldInterpolator(ref, m, grid);
      std::vector<cv::Point2f> hull;
      cv::convexHull(std::vector<cv::Point2f>(ref.begin(), ref.end()), hull);
      ef.outside.assign(field.size(), 0);
      for (int r = 0; r < grid.rows; ++r)
        for (int c = 0; c < grid.cols; ++c)
          ef.outside[static_cast<size_t>(r * grid.cols + c)] = cv::pointPolygonTest(hull, grid.point(r, c), false) < 0;
      ef.untracked_run.assign(n, 0);
      ef.truth = FieldInterpolator(t.marker_ref_px, {}, grid);
    }
    {  // The floor: the field of the true markers visible in this frame (what a tracker that sees them all, and
       // only them, would make), against the field of all true markers.
      Field vis_field;
      ef.truth.apply(t.marker_px, t.marker_visible, vis_field);
      for (size_t g = 0; g < field.size(); ++g) {
        const double ex = vis_field.dx[g] - truth.dx[g], ey = vis_field.dy[g] - truth.dy[g];
        floor_se += ex * ex + ey * ey;
      }
    }
    std::vector<cv::Point2f> d(n);
    for (size_t i = 0; i < n; ++i) d[i] = fpos[i] - ref[i];
    auto true_disp = [&](size_t i) {
      const auto j = static_cast<size_t>(match[i]);
      return t.marker_px[j] - t.marker_ref_px[j];
    };
    // Which markers the pipeline's field takes as measured (tracked and not replaced; the others are left to the
    // interpolation, pipeline.cpp); a marker set to its truth becomes measured.
    std::vector<uint8_t> known(n);
    for (size_t i = 0; i < n; ++i) known[i] = trk[i] && fpos[i] == pos[i];
    std::vector<uint8_t> at_truth(n, 0);
    auto set_true = [&](size_t i) {
      d[i] = true_disp(i);
      known[i] = 1;
      at_truth[i] = 1;
    };
    Field st[kStages];
    st[0] = field;
    for (size_t i = 0; i < n; ++i) {  // 1: tracks far off their marker
      if (match[i] < 0 || !trk[i] || !(fpos[i] == pos[i])) continue;
      const auto j = static_cast<size_t>(match[i]);
      if (std::hypot(pos[i].x - t.marker_px[j].x, pos[i].y - t.marker_px[j].y) > k640) set_true(i);
    }
    ef.all.apply_displacements(d, known, st[1]);
    for (size_t i = 0; i < n; ++i)  // 2: the measured tracks' displacements from their true marker's rest position
      if (match[i] >= 0 && known[i] && !at_truth[i])
        d[i] = pos[i] - t.marker_ref_px[static_cast<size_t>(match[i])];
    ef.all.apply_displacements(d, known, st[2]);
    for (size_t i = 0; i < n; ++i)
      if (match[i] >= 0 && trk[i] && fpos[i] == pos[i]) set_true(i);
    ef.all.apply_displacements(d, known, st[3]);
    for (size_t i = 0; i < n; ++i)
      if (match[i] >= 0 && trk[i]) set_true(i);
    ef.all.apply_displacements(d, known, st[4]);
    for (size_t i = 0; i < n; ++i)
      if (match[i] >= 0) set_true(i);
    ef.all.apply_displacements(d, known, st[5]);
    ef.matched.apply_displacements(d, st[6]);
    double fse = 0;
    for (size_t g = 0; g < field.size(); ++g) {
      const int o = ef.outside[g];
      for (int k = 0; k < kStages; ++k) {
        const double ex = st[k].dx[g] - truth.dx[g], ey = st[k].dy[g] - truth.dy[g];
        se[k][o] += ex * ex + ey * ey;
        ef.se[k] += ex * ex + ey * ey;
        if (k == 0) {
          fse += ex * ex + ey * ey;
          const int r = static_cast<int>(g) / grid.cols, c = static_cast<int>(g) % grid.cols;
          const bool ring = r == 0 || c == 0 || r == grid.rows - 1 || c == grid.cols - 1;
          (ring ? se_border_ring : se_inner) += ex * ex + ey * ey;
          ++(ring ? cells_border_ring : cells_inner);
          const float e = static_cast<float>(std::sqrt(ex * ex + ey * ey));
          if (e > ef.worst_cell) {
            ef.worst_cell = e;
            ef.worst_cell_rc = static_cast<int>(g);
            ef.worst_cell_frame = f;
          }
        }
      }
      ++cells[o];
    }
    ef.cells += static_cast<long>(field.size());
    frame_se.push_back(fse);
    // Coverage of the visible true markers.
    std::vector<int> track_of(t.marker_px.size(), -1);
    for (size_t i = 0; i < n; ++i)
      if (match[i] >= 0) track_of[static_cast<size_t>(match[i])] = static_cast<int>(i);
    for (size_t i = 0; i < n; ++i) ef.untracked_run[i] = trk[i] ? 0 : ef.untracked_run[i] + 1;
    const auto& t0 = ep.truth.front();
    const float spacing = tr.spacing();
    const cv::Point2d cpx = t.state.in_contact ? cv::Point2d(0, 0) : cv::Point2d(-1e9, -1e9);
    (void)cpx;
    for (size_t j = 0; j < t.marker_px.size(); ++j) {
      if (!t.marker_visible[j]) continue;
      ++vis;
      const int i = track_of[j];
      if (i < 0) {
        ++nr;
        ef.not_in_ref.resize(t.marker_px.size(), 0);
        ++ef.not_in_ref[j];
        int nb = 0;
        for (size_t q = 0; q < t.marker_ref_px.size(); ++q) {
          const float dd = std::hypot(t.marker_ref_px[q].x - t.marker_ref_px[j].x, t.marker_ref_px[q].y - t.marker_ref_px[j].y);
          nb += q != j && dd < 1.25f * spacing;
        }
        nr_lattice_border += nb < 4;
        bool inv = false;
        for (int g = 0; g < lead_in; ++g) inv = inv || !ep.truth[static_cast<size_t>(g)].marker_visible[j];
        nr_invisible_at_ref += inv;
        nr_dark_at_ref += !t0.marker_surround_dark.empty() && t0.marker_surround_dark[j] > 0.f;
        const auto& b = grid.bounds;
        const auto& p = t.marker_ref_px[j];
        nr_grid_side += p.x < b.x_min || p.x > b.x_max || p.y < b.y_min || p.y > b.y_max;
        continue;
      }
      const auto ui = static_cast<size_t>(i);
      const bool tracked_ok = trk[ui] && std::hypot(pos[ui].x - t.marker_px[j].x, pos[ui].y - t.marker_px[j].y) <= 0.5f * spacing;
      if (tracked_ok) continue;
      ++lost;
      if (t.state.in_contact) {
        const double rad = (t.state.radius_mm > 0 ? t.state.radius_mm : 5.0);
        (void)rad;
      }
      lost_dark += !t.marker_surround_dark.empty() && t.marker_surround_dark[j] > 0.f;
      lost_long += ef.untracked_run[ui] >= 10;
      if (std::getenv("DIAG_LOSTLIST") && ef.untracked_run[ui] == 1) {  // the frame a visible marker's track is lost
        const auto& pr = ep.truth[static_cast<size_t>(f - 1)];
        std::printf("  lost: %s f %d track %d true (%.1f, %.1f) moved %.1f px since ref, step %.2f px, filled at (%.1f, "
                    "%.1f) error %.1f px, surround dark %.2f, tracked %d\n",
                    std::string(event_name(ep.label)).c_str(), f, i, t.marker_px[j].x, t.marker_px[j].y,
                    std::hypot(t.marker_px[j].x - t.marker_ref_px[j].x, t.marker_px[j].y - t.marker_ref_px[j].y),
                    std::hypot(t.marker_px[j].x - pr.marker_px[j].x, t.marker_px[j].y - pr.marker_px[j].y), pos[ui].x,
                    pos[ui].y, std::hypot(pos[ui].x - t.marker_px[j].x, pos[ui].y - t.marker_px[j].y),
                    t.marker_surround_dark.empty() ? 0.f : t.marker_surround_dark[j], static_cast<int>(trk[ui]));
      }
      lost_run1 += ef.untracked_run[ui] == 1;
      lost_on_object += t.state.in_contact && (std::hypot(t.marker_px[j].x - t.marker_ref_px[j].x,
                                                          t.marker_px[j].y - t.marker_ref_px[j].y) > 0.1f * spacing);
    }
    (void)lost_filled_by_check;
  }
  void end_episode(EpisodeFields& ef, const std::string& cls, uint64_t seed) {
    Ep e{};
    for (int k = 0; k < kStages; ++k) e.se[k] = ef.se[k];
    e.cells = ef.cells;
    e.cls = cls;
    e.seed = seed;
    e.worst_cell = ef.worst_cell;
    e.rc = ef.worst_cell_rc;
    e.frame = ef.worst_cell_frame;
    episodes.push_back(e);
    auto& c = class_se[cls];
    for (int k = 0; k < kStages; ++k) c[static_cast<size_t>(k)] += ef.se[k];
    class_cells[cls] += ef.cells;
  }
  void print() const {
    const long all = cells[0] + cells[1];
    std::printf("\nfield RMSE breakdown (vs the true markers' field), cumulative: RMSE all cells | inside hull (%.1f %% "
                "of cells) | outside hull (extrapolated), and the share of the total squared error outside\n",
                100.0 * cells[0] / std::max(1L, all));
    for (int k = 0; k < kStages; ++k) {
      const double tot = se[k][0] + se[k][1];
      std::printf("  %-32s %.3f | %.3f | %.3f  (outside share %.1f %%)\n", kStageName[k], std::sqrt(tot / std::max(1L, all)),
                  std::sqrt(se[k][0] / std::max(1L, cells[0])), std::sqrt(se[k][1] / std::max(1L, cells[1])),
                  100.0 * se[k][1] / std::max(1e-30, tot));
    }
    std::printf("  pipeline field: grid border ring (rows/cols 0, 29) RMSE %.3f (%.1f %% of the squared error), inner "
                "cells %.3f\n",
                std::sqrt(se_border_ring / std::max(1L, cells_border_ring)),
                100.0 * se_border_ring / std::max(1e-30, se_border_ring + se_inner),
                std::sqrt(se_inner / std::max(1L, cells_inner)));
    for (const auto& [cls, v] : class_se) {
      const long c = class_cells.at(cls);
      std::printf("  class %-20s", cls.c_str());
      for (int k = 0; k < kStages; ++k) std::printf(" %.3f", std::sqrt(v[static_cast<size_t>(k)] / std::max(1L, c)));
      std::printf("\n");
    }
    std::printf("  floor: the field of the true markers visible in each frame (perfectly tracked) is %.3f px RMSE from "
                "the field of all true markers\n", std::sqrt(floor_se / std::max(1L, all)));
    auto fs = frame_se;
    std::sort(fs.begin(), fs.end(), std::greater<>());
    double tot = 0;
    for (double v : fs) tot += v;
    auto share = [&](double q) {
      double s = 0;
      const auto m = static_cast<size_t>(std::ceil(q * static_cast<double>(fs.size())));
      for (size_t i = 0; i < m && i < fs.size(); ++i) s += fs[i];
      return 100.0 * s / std::max(1e-30, tot);
    };
    std::printf("  squared error in the worst 1 %% of frames: %.1f %%, worst 5 %%: %.1f %%, worst 10 %%: %.1f %%\n",
                share(0.01), share(0.05), share(0.1));
    auto eps = episodes;
    std::sort(eps.begin(), eps.end(), [](const Ep& a, const Ep& b) { return a.se[0] > b.se[0]; });
    double etot = 0;
    for (const auto& e : eps) etot += e.se[0];
    std::printf("  worst episodes (share of the total squared error; RMSE per stage; largest cell error, cell, frame):\n");
    for (size_t i = 0; i < std::min<size_t>(10, eps.size()); ++i) {
      const auto& e = eps[i];
      std::printf("    %-18s seed %-6llu %5.1f %%  ", e.cls.c_str(), static_cast<unsigned long long>(e.seed),
                  100.0 * e.se[0] / std::max(1e-30, etot));
      for (int k = 0; k < kStages; ++k) std::printf(" %.3f", std::sqrt(e.se[k] / std::max(1L, e.cells)));
      std::printf("  max %.2f px at (%d,%d) f %d\n", e.worst_cell, e.rc / 30, e.rc % 30, e.frame);
    }
    std::printf("\ncoverage: visible marker-frames %ld, not tracked %ld (%.2f %%)\n", vis, nr + lost,
                100.0 * (nr + lost) / std::max(1L, vis));
    std::printf("  not in the reference %ld (%.2f %%): on the lattice's outer ring %ld, invisible in some reference frame "
                "%ld, clutter touching it in frame 0 %ld, rest position outside the grid %ld\n",
                nr, 100.0 * nr / std::max(1L, vis), nr_lattice_border, nr_invisible_at_ref, nr_dark_at_ref, nr_grid_side);
    std::printf("  visible in frame 0, not in the reference: %ld markers; followed from their true position through the "
                "reference frames (relaxed refine): not found in frame 0 %ld, missed in > 30 %% of the frames %ld, moved > 1 px "
                "%ld, steady (rejected by the spacing / lattice tests or never searched) %ld\n",
                probe_markers, probe_not_found, probe_misses, probe_moved, probe_steady);
    std::printf("  in the reference, not tracked %ld (%.2f %%): clutter touching it %ld, untracked >= 10 frames in a row "
                "%ld, first frame untracked %ld, moved > 0.1 spacing during a contact %ld\n",
                lost, 100.0 * lost / std::max(1L, vis), lost_dark, lost_long, lost_run1, lost_on_object);
  }
};
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  const int width = argc > 1 ? std::atoi(argv[1]) : 320;
  const int per_class = argc > 2 ? std::atoi(argv[2]) : 2;
  const bool slip_only = argc > 3 && std::string(argv[3]) == "slip";
  sim::SimConfig cfg;
  cfg.sensor = width == 640 ? sim::SensorModel::fv640() : sim::SensorModel::fv320();
  if (const char* v = std::getenv("DIAG_RENDER")) {  // clean | worst | flat (typical on a flat scene)
    const std::string r = v;
    if (r == "clean") cfg.render = sim::RenderOptions::clean();
    if (r == "worst") cfg.render = sim::RenderOptions::worst();
    if (r == "flat") cfg.render.cluttered_background = false;
  }
  if (const char* v = std::getenv("DIAG_NOISE")) cfg.render.noise_sigma = std::atof(v);
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeOptions eo;
  if (const char* v = std::getenv("DIAG_HELD_OUT"); v && std::atoi(v) != 0) eo.objects = sim::ObjectSet::HeldOut;
  sim::EpisodeGenerator gen(cfg, eo);
  const int lead_in = gen.options().lead_in_frames;
  std::vector<EventClass> classes;
  if (slip_only) {
    classes = {EventClass::TranslationalSlip, EventClass::RotationalSlip, EventClass::Rolling};
  } else {
    for (int c = 0; c < kNumEventClasses; ++c) classes.push_back(static_cast<EventClass>(c));
  }
  if (const char* v = std::getenv("DIAG_CLASS")) {  // one class only, by name
    std::vector<EventClass> one;
    for (EventClass c : classes)
      if (std::string(event_name(c)) == v) one.push_back(c);
    classes = one;
  }
  std::map<std::string, Bin> bins;
  std::map<std::string, eval::Score> per_class_score;
  long total_visible = 0, not_in_ref = 0, not_in_ref_seen_at_rest = 0, missed_in_ref = 0, swaps = 0, swap_identity = 0,
       swap_fast = 0, spurious = 0, frames = 0;
  double field_se_actual = 0, field_se_truepos = 0;
  long field_cells = 0;
  std::vector<std::pair<double, double>> bias;  // per (episode, marker): |mean error|, rms residual
  std::map<std::string, long> swap_where;
  std::map<std::string, std::array<double, 3>> by_check;  // count, squared displacement error of track, of field pos
  std::map<std::string, std::vector<float>> by_check_err;  // the track's displacement errors
  std::map<std::string, std::array<double, 5>> disp_err_list;  // DIAG_DISPERR: frames, sums of errors, last frame
  std::map<std::string, std::array<double, 4>> untracked_list;  // DIAG_UNTRACKED: frames, sums of fill error, moved, dark
  FieldBreakdown fb;
  double process_s = 0;
  long processed = 0;
  uint64_t seed = slip_only ? 50'000 : 0;
  for (int k = 0; k < per_class; ++k) {
    for (EventClass c : classes) {
      uint64_t s = slip_only ? ++seed : 1000 * static_cast<uint64_t>(c) + static_cast<uint64_t>(k) + 1;
      if (const char* v = std::getenv("DIAG_EPISODE_SEED")) {  // with DIAG_CLASS and 1 episode per class: this seed
        if (k > 0) continue;
        s = std::strtoull(v, nullptr, 10);
      }
      if (const char* v = std::getenv("DIAG_SEED"))  // one episode only, by seed
        if (std::strtoull(v, nullptr, 10) != s) continue;
      const auto ep = gen.generate(c, s);
      PipelineOptions po;
      env_option("DIAG_POLISH", po.detector.polish);
      env_option("DIAG_FIT", po.detector.subpixel_fit);
      env_option("DIAG_SMOOTH", po.interpolation.smoothing);
      env_option("DIAG_MIN_NCC", po.detector.min_ncc);
      env_option("DIAG_LOST", po.tracker.lost_fraction);
      env_option("DIAG_GATE", po.tracker.gate_fraction);
      env_option("DIAG_SEARCH", po.tracker.search_fraction);
      env_option("DIAG_OUTLIER", po.tracker.outlier_px);
      env_option("DIAG_QUAD", po.tracker.quadratic_fits);
      env_option("DIAG_ADOPT", po.tracker.adopt_markers);
      env_option("DIAG_ADOPT_STILL", po.tracker.adopt_still_px);
      env_option("DIAG_ADOPT_FAST", po.tracker.adopt_fast_frames);
      env_option("DIAG_ADOPT_FAST_PX", po.tracker.adopt_fast_px);
      env_option("DIAG_ADOPT_MOVING", po.tracker.adopt_moving_frames);
      env_option("DIAG_ADOPT_MOVING_NCC", po.tracker.adopt_moving_ncc);
      env_option("DIAG_ADOPT_MOVING_RESIDUAL", po.tracker.adopt_moving_residual_px);
      env_option("DIAG_ADOPT_OUTER", po.tracker.adopt_outer);
      env_option("DIAG_COMPLETE", po.tracker.complete_lattice);
      env_option("DIAG_LATTICE", po.tracker.lattice_fraction);
      env_option("DIAG_KEEPSTEP", po.tracker.keep_step_fraction);
      env_option("DIAG_NBNCC", po.tracker.neighbour_ncc);
      env_option("DIAG_COHERENT", po.tracker.coherent_neighbours);
      env_option("DIAG_COHERENT_PX", po.tracker.coherent_px);
      env_option("DIAG_WIDE", po.tracker.wide_fraction);
      env_option("DIAG_WIDE_NCC", po.tracker.wide_ncc);
      env_option("DIAG_WIDE_FRAMES", po.tracker.wide_frames);
      env_option("DIAG_REPAIR", po.tracker.repair_frames);
      env_option("DIAG_EXCUSED_EDGE", po.tracker.excused_edge_px);
      env_option("DIAG_SLIDE", po.tracker.adopt_slide_fraction);
      env_option("DIAG_MAXDISP", po.tracker.max_displacement_fraction);
      env_option("DIAG_TRUSTED_EDGE", po.tracker.trusted_edge_radius);
      env_option("DIAG_TRUSTED_NCC", po.tracker.trusted_ncc);
      env_option("DIAG_RELAXED_IN_FIELD", po.tracker.relaxed_in_field);
      env_option("DIAG_REPAIR_PX", po.tracker.repair_px);
      env_option("DIAG_REPAIR_STILL", po.tracker.repair_still_px);
      env_option("DIAG_REFMOTION", po.tracker.max_reference_motion);
      env_option("DIAG_REFMISS", po.tracker.max_reference_misses);
      Pipeline p(po);
      FrameResult r;
      std::vector<int> match;
      eval::Score sc;
      std::vector<double> mx, my, mxx, myy;
      std::vector<int> cnt;
      size_t first_count = 0;  // markers in the reference before any adoption
      EpisodeFields ef;
      for (size_t f = 0; f < ep.images.size(); ++f) {
        const double c0 = cpu_seconds();
        p.process(ep.images[f], r);
        if (static_cast<int>(f) >= lead_in) {
          process_s += cpu_seconds() - c0;
          ++processed;
        }
        if (static_cast<int>(f) < lead_in || !p.tracker().has_reference()) continue;
        const auto& t = ep.truth[f];
        const auto ref = p.tracker().reference();
        const auto pos = p.tracker().positions();
        const auto trk = p.tracker().tracked();
        const float spacing = p.tracker().spacing();
        eval::Output o{ref, pos, trk, &r.field, r.stats.status == TrackingStatus::Ok};
        const bool first = match.size() != ref.size();
        eval::score_frame(t, o, spacing, match, sc);
        if (first && cnt.empty()) first_count = ref.size();
        if (first) {  // the reference, or markers adopted into it (appended)
          spurious += std::count(match.begin() + static_cast<std::ptrdiff_t>(cnt.size()), match.end(), -1);
          if (std::getenv("DIAG_SPURIOUS"))  // which reference markers stand for no true marker (adopted: f > lead-in)
            for (size_t i = cnt.size(); i < match.size(); ++i)
              if (match[i] < 0)
                std::printf("  spurious: seed %llu f %zu marker %zu at (%.1f, %.1f)\n", static_cast<unsigned long long>(s),
                            f, i, ref[i].x, ref[i].y);
          mx.resize(ref.size(), 0);
          my.resize(ref.size(), 0);
          mxx.resize(ref.size(), 0);
          myy.resize(ref.size(), 0);
          cnt.resize(ref.size(), 0);
        }
        ++frames;
        if (std::getenv("DIAG_TRACE")) {
          double max_step = 0;
          for (size_t j = 0; j < t.marker_px.size(); ++j)
            max_step =
                std::max(max_step, static_cast<double>(std::hypot(t.marker_px[j].x - ep.truth[f - 1].marker_px[j].x,
                                                                  t.marker_px[j].y - ep.truth[f - 1].marker_px[j].y)));
          std::printf("%s f %zu status %d tracked %d filled %d outliers %d max true step %.2f\n",
                      std::string(event_name(ep.label)).c_str(), f, static_cast<int>(r.stats.status), r.stats.tracked,
                      r.stats.filled, r.stats.outliers, max_step);
        }
        if (const char* v = std::getenv("DIAG_PROBE")) {  // what the detector makes of track v's true marker
          const auto ti = static_cast<size_t>(std::atoi(v));
          if (ti < match.size() && match[ti] >= 0) {
            const cv::Point2f tp = t.marker_px[static_cast<size_t>(match[ti])];
            const auto& tr = p.tracker();
            for (bool relaxed : {false, true}) {
              const auto d = tr.detector().refine(ep.images[f], tp, 2.f, tr.marker_radius(), relaxed);
              std::printf("  probe %zu f %zu relaxed %d: %s", ti, f, relaxed, d ? "found" : "none");
              if (d)
                std::printf(" at %.2f px score %.2f contrast %.0f rays %d radius %.2f rms %.3f r", std::hypot(d->position.x - tp.x, d->position.y - tp.y),
                            d->score, d->contrast, d->edge_rays, d->edge_radius, d->edge_rms / tr.marker_radius());
              std::printf("; visible %d seen %.2f surround dark %.2f\n", (int)t.marker_visible[static_cast<size_t>(match[ti])],
                          t.marker_seen_fraction.empty() ? 1.f : t.marker_seen_fraction[static_cast<size_t>(match[ti])],
                          t.marker_surround_dark.empty() ? 0.f : t.marker_surround_dark[static_cast<size_t>(match[ti])]);
            }
          }
        }
        if (const char* v = std::getenv("DIAG_TRACK")) {  // one track's story: position, neighbours tracked
          const auto ti = static_cast<size_t>(std::atoi(v));
          if (ti < ref.size()) {
            std::vector<std::pair<float, size_t>> nb;
            for (size_t q = 0; q < ref.size(); ++q)
              if (q != ti) nb.push_back({std::hypot(ref[q].x - ref[ti].x, ref[q].y - ref[ti].y), q});
            std::sort(nb.begin(), nb.end());
            int nt6 = 0, nt12 = 0;
            for (size_t q = 0; q < std::min<size_t>(12, nb.size()); ++q) {
              nt12 += trk[nb[q].second];
              if (q < 6) nt6 += trk[nb[q].second];
            }
            const int j = ti < match.size() ? match[ti] : -1;
            std::printf("  track %zu f %zu pos (%.2f, %.2f) tracked %d true (%.2f, %.2f) ref (%.1f, %.1f) nb tracked %d/6 "
                        "%d/12 nearest nb %.1f px\n",
                        ti, f, pos[ti].x, pos[ti].y, trk[ti], j >= 0 ? t.marker_px[static_cast<size_t>(j)].x : NAN,
                        j >= 0 ? t.marker_px[static_cast<size_t>(j)].y : NAN, ref[ti].x, ref[ti].y, nt6, nt12,
                        nb.empty() ? 0.f : nb[0].first);
          }
        }
        std::vector<int> track_of(t.marker_px.size(), -1);
        for (size_t i = 0; i < match.size(); ++i)
          if (match[i] >= 0) track_of[static_cast<size_t>(match[i])] = static_cast<int>(i);
        // Contact geometry for "object behind the dot".
        const auto& st = t.state;
        const cv::Point2d cpx = cfg.sensor.mm_to_px({st.center_x_mm, st.center_y_mm});
        const double rad_px = (st.radius_mm > 0 ? st.radius_mm : 5.0) * cfg.sensor.px_per_mm;
        const bool obj_near_possible = st.in_contact;
        std::vector<cv::Point2f> true_pos_for_tracks(ref.size());
        std::vector<uint8_t> valid(ref.size(), 0);
        for (size_t j = 0; j < t.marker_px.size(); ++j) {
          const int i = track_of[j];
          const bool vis = t.marker_visible[j];
          const float sd = t.marker_surround_dark.empty() ? 0.f : t.marker_surround_dark[j];
          const float seen = t.marker_seen_fraction.empty() ? 1.f : t.marker_seen_fraction[j];
          const bool on_obj =
              obj_near_possible && std::hypot(t.marker_px[j].x - cpx.x, t.marker_px[j].y - cpx.y) < 1.3 * rad_px;
          float e = NAN;
          bool tracked = false, swapped = false;
          if (i >= 0 && trk[static_cast<size_t>(i)]) {
            e = std::hypot(pos[static_cast<size_t>(i)].x - t.marker_px[j].x,
                           pos[static_cast<size_t>(i)].y - t.marker_px[j].y);
            if (e > 0.5f * spacing) {
              swapped = true;
            } else {
              tracked = true;
              const auto ui = static_cast<size_t>(i);
              const double ex = pos[ui].x - t.marker_px[j].x, ey = pos[ui].y - t.marker_px[j].y;
              mx[ui] += ex;
              my[ui] += ey;
              mxx[ui] += ex * ex;
              myy[ui] += ey * ey;
              ++cnt[ui];
            }
          }
          if (tracked) {  // tracked markers by their check: displacement errors of the track and of the field position
            const auto ui = static_cast<size_t>(i);
            const auto fpos = p.tracker().field_positions();
            const cv::Point2f td = t.marker_px[j] - t.marker_ref_px[j];
            const cv::Point2f de = pos[ui] - ref[ui] - td, ef2 = fpos[ui] - ref[ui] - td;
            std::string key(check_name(p.tracker().checks()[ui].check));
            if (!(fpos[ui] == pos[ui]) && p.tracker().checks()[ui].check == MarkerCheck::Tracked) key = "tracked, out (weak)";
            auto& a = by_check[key];
            a[0] += 1;
            a[1] += de.x * de.x + de.y * de.y;
            a[2] += ef2.x * ef2.x + ef2.y * ef2.y;
            by_check_err[key].push_back(std::hypot(de.x, de.y));
            if (const char* v = std::getenv("DIAG_DISPERR"))  // tracks in the field whose displacement is this far off
              if (fpos[ui] == pos[ui] && std::hypot(de.x, de.y) > std::atof(v)) {
                auto& a2 = disp_err_list[std::string(event_name(ep.label)) + " " + std::to_string(s) + " marker " +
                                         std::to_string(i) + " " + key];
                const cv::Point2f pe = pos[ui] - t.marker_px[j], re = ref[ui] - t.marker_ref_px[j];
                a2[0] += 1;
                a2[1] += std::hypot(de.x, de.y);
                a2[2] += std::hypot(pe.x, pe.y);
                a2[3] += std::hypot(re.x, re.y);
                a2[4] = std::max(a2[4], static_cast<double>(f));
              }
          }
          if (const char* v = std::getenv("DIAG_OFF"))  // tracked markers more than this (px) off their true marker
            if (tracked && e > std::atof(v))
              std::printf("  off: seed %llu f %zu track %d (of %zu at the reference) at (%.1f, %.1f) true (%.1f, %.1f) "
                          "error %.2f ref (%.1f, %.1f) true ref (%.1f, %.1f) check %s residual %.2f spread %.2f\n",
                          static_cast<unsigned long long>(s), f, i, cnt.empty() ? ref.size() : first_count,
                          pos[static_cast<size_t>(i)].x, pos[static_cast<size_t>(i)].y, t.marker_px[j].x,
                          t.marker_px[j].y, e, ref[static_cast<size_t>(i)].x, ref[static_cast<size_t>(i)].y,
                          t.marker_ref_px[j].x, t.marker_ref_px[j].y,
                          std::string(check_name(p.tracker().checks()[static_cast<size_t>(i)].check)).c_str(),
                          p.tracker().checks()[static_cast<size_t>(i)].residual,
                          p.tracker().checks()[static_cast<size_t>(i)].spread);
          if (swapped) {
            ++swaps;
            if (std::getenv("DIAG_TRACE"))
              std::printf("  swap: seed %llu f %zu track %d at (%.1f, %.1f) true (%.1f, %.1f) error %.2f check %s residual "
                          "%.2f spread %.2f\n",
                          static_cast<unsigned long long>(s), f, i, pos[static_cast<size_t>(i)].x,
                          pos[static_cast<size_t>(i)].y, t.marker_px[j].x, t.marker_px[j].y, e,
                          std::string(check_name(p.tracker().checks()[static_cast<size_t>(i)].check)).c_str(),
                          p.tracker().checks()[static_cast<size_t>(i)].residual,
                          p.tracker().checks()[static_cast<size_t>(i)].spread);
            // Identity swap: the track sits on another true marker.
            const auto ui = static_cast<size_t>(i);
            bool on_other = false;
            for (size_t q = 0; q < t.marker_px.size(); ++q)
              if (q != j && std::hypot(pos[ui].x - t.marker_px[q].x, pos[ui].y - t.marker_px[q].y) < 0.3f * spacing)
                on_other = true;
            swap_identity += on_other;
            const auto& prev = ep.truth[f - 1];
            const double step =
                std::hypot(t.marker_px[j].x - prev.marker_px[j].x, t.marker_px[j].y - prev.marker_px[j].y);
            swap_fast += step > 0.15 * spacing;
            swap_where[std::string(event_name(ep.label)) + (on_other ? " on-other-marker" : " off-lattice") +
                       (vis ? " vis" : " invis") + (sd > 0.2f ? " cluttered" : "") + (on_obj ? " on-object" : "") +
                       (step > 0.15 * spacing ? " fast" : "")]++;
          }
          if (i >= 0) {
            true_pos_for_tracks[static_cast<size_t>(i)] = t.marker_px[j];
            valid[static_cast<size_t>(i)] = trk[static_cast<size_t>(i)];
          }
          if (!vis) continue;
          ++total_visible;
          if (i < 0) {
            ++not_in_ref;
            // Was this marker visible throughout the reference frames?
            bool all = true;
            for (int g = 0; g < lead_in; ++g) all = all && ep.truth[static_cast<size_t>(g)].marker_visible[j];
            not_in_ref_seen_at_rest += all;
          } else if (!tracked && !swapped) {
            ++missed_in_ref;
            if (std::getenv("DIAG_UNTRACKED") && i >= 0) {  // visible, in the reference, untracked: by marker
              auto& u = untracked_list[std::string(event_name(ep.label)) + " " + std::to_string(s) + " marker " +
                                       std::to_string(i)];
              const auto ui = static_cast<size_t>(i);
              u[0] += 1;
              u[1] += std::hypot(pos[ui].x - t.marker_px[j].x, pos[ui].y - t.marker_px[j].y);
              u[2] += std::hypot(t.marker_px[j].x - t.marker_ref_px[j].x, t.marker_px[j].y - t.marker_ref_px[j].y);
              u[3] += t.marker_surround_dark.empty() ? 0.f : t.marker_surround_dark[j];
            }
          }
          auto add = [&](const std::string& n) {
            auto& b = bins[n];
            ++b.visible;
            b.tracked += tracked;
            if (tracked) b.e.push_back(e);
          };
          add("all");
          add(std::string("class ") + std::string(event_name(ep.label)));
          add(sd <= 0.f   ? "surround dark 0"
              : sd < 0.1f ? "surround dark <0.1"
              : sd < 0.3f ? "surround dark 0.1-0.3"
                          : "surround dark >=0.3");
          add(seen >= 0.99f   ? "seen 1"
              : seen >= 0.9f  ? "seen 0.9-0.99"
              : seen >= 0.75f ? "seen 0.75-0.9"
                              : "seen 0.5-0.75");
          add(on_obj ? "object behind" : "no object behind");
          if (sd <= 0.f && seen >= 0.99f && !on_obj) add("clean (no clutter, full, no object)");
        }
        // Field: actual vs made from the true positions of the same tracked markers (position error removed).
        const GridSpec grid = GridSpec::from_bounds(r.field.bounds, r.field.rows, r.field.cols);
        const Field truth_markers = interpolate_field(t.marker_ref_px, t.marker_px, {}, grid);
        std::vector<cv::Point2f> ref_true(ref.size());
        std::vector<uint8_t> v2 = valid;
        for (size_t i = 0; i < ref.size(); ++i) {
          if (match[i] < 0) {
            v2[i] = 0;
            ref_true[i] = ref[i];
            true_pos_for_tracks[i] = ref[i];
          } else {
            ref_true[i] = t.marker_ref_px[static_cast<size_t>(match[i])];
          }
        }
        const Field tp = interpolate_field(ref_true, true_pos_for_tracks, v2, grid);
        for (size_t g = 0; g < r.field.size(); ++g) {
          const double ax = r.field.dx[g] - truth_markers.dx[g], ay = r.field.dy[g] - truth_markers.dy[g];
          const double bx = tp.dx[g] - truth_markers.dx[g], by = tp.dy[g] - truth_markers.dy[g];
          field_se_actual += ax * ax + ay * ay;
          field_se_truepos += bx * bx + by * by;
        }
        field_cells += static_cast<long>(r.field.size());
        fb.frame(ef, t, p.tracker(), match, r.field, truth_markers, static_cast<int>(f), lead_in, ep);
      }
      fb.end_episode(ef, std::string(event_name(ep.label)), s);
      if (std::getenv("DIAG_NOTREF"))  // true markers visible but never in the reference, by episode
        for (size_t j = 0; j < ef.not_in_ref.size(); ++j)
          if (ef.not_in_ref[j] >= 5)
            std::printf("  notref %s seed %llu true marker %zu rest (%.1f, %.1f) frames %d; last frame: contrast %.1f seen %.2f "
                        "surround dark %.2f\n",
                        std::string(event_name(ep.label)).c_str(), static_cast<unsigned long long>(s), j,
                        ep.truth.front().marker_ref_px[j].x, ep.truth.front().marker_ref_px[j].y, ef.not_in_ref[j],
                        ep.truth.back().marker_contrast[j], ep.truth.back().marker_seen_fraction[j],
                        ep.truth.back().marker_surround_dark[j]);
      fb.probe_reference(ep, p.tracker(), match, lead_in);
      if (std::getenv("DIAG_REFERR")) {  // reference markers off their true rest position at the episode's end
        const auto ref = p.tracker().reference();
        const auto& t = ep.truth.back();
        for (size_t i = 0; i < ref.size() && i < match.size(); ++i) {
          if (match[i] < 0) continue;
          const cv::Point2f e = ref[i] - t.marker_ref_px[static_cast<size_t>(match[i])];
          const auto& tr = p.tracker();
          const auto d = tr.detector().refine(ep.images[static_cast<size_t>(lead_in - 1)], ref[i], 1.f, tr.marker_radius());
          const bool clean = d && d->edge_rays >= 20 && d->edge_rms <= 0.03f * tr.marker_radius();
          if (i < first_count)
            std::printf("  refclean %d err %.2f\n", clean ? 1 : 0, std::hypot(e.x, e.y));
          else
            std::printf("  adoptederr %s %llu marker %zu err %.2f\n", std::string(event_name(ep.label)).c_str(),
                        static_cast<unsigned long long>(s), i, std::hypot(e.x, e.y));
          if (std::hypot(e.x, e.y) > 0.5f * static_cast<float>(cfg.sensor.width) / 640.f)
            std::printf("  referr %s seed %llu marker %zu%s at (%.1f, %.1f) off (%.2f, %.2f) tracked frames %d clean %d\n",
                        std::string(event_name(ep.label)).c_str(), static_cast<unsigned long long>(s), i,
                        i >= first_count ? " adopted" : "", ref[i].x, ref[i].y, e.x, e.y, i < cnt.size() ? cnt[i] : 0, clean);
        }
      }
      for (size_t i = 0; i < cnt.size(); ++i) {
        if (cnt[i] < 10) continue;
        const double ax = mx[i] / cnt[i], ay = my[i] / cnt[i];
        const double vx = mxx[i] / cnt[i] - ax * ax, vy = myy[i] / cnt[i] - ay * ay;
        bias.push_back({std::hypot(ax, ay), std::sqrt(std::max(0.0, vx + vy))});
      }
      per_class_score[std::string(event_name(ep.label))].add(sc);
    }
  }
  std::printf("%dx%d, %d episodes per class%s, %ld scored frames\n", cfg.sensor.width, cfg.sensor.height, per_class,
              slip_only ? " (slip classes)" : "", frames);
  std::printf(
      "visible marker-frames %ld: not in the reference %ld (%.2f %%; %ld of them visible through all reference "
      "frames), in the reference but not tracked %ld (%.2f %%); spurious reference markers %ld\n",
      total_visible, not_in_ref, 100.0 * not_in_ref / std::max(1L, total_visible), not_in_ref_seen_at_rest,
      missed_in_ref, 100.0 * missed_in_ref / std::max(1L, total_visible), spurious);
  for (const auto& [n, b] : bins) print_bin(n.c_str(), b, total_visible);
  std::vector<double> bm, bn;
  for (auto [b, n] : bias) {
    bm.push_back(b);
    bn.push_back(n);
  }
  auto med = [](std::vector<double> v) -> double {
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  auto p90 = [](std::vector<double> v) -> double {
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(0.9 * v.size()), v.end());
    return v[static_cast<size_t>(0.9 * v.size())];
  };
  std::printf(
      "per track (episode x marker): |mean error| (bias) median %.3f p90 %.3f; rms residual (noise) median %.3f "
      "p90 %.3f\n",
      med(bm), p90(bm), med(bn), p90(bn));
  std::printf(
      "field RMSE vs true markers' field: %.3f px actual, %.3f px from the true positions of the same tracked "
      "markers (what the missing/unmatched markers alone cost)\n",
      std::sqrt(field_se_actual / std::max(1L, field_cells)), std::sqrt(field_se_truepos / std::max(1L, field_cells)));
  std::printf("swaps %ld: on another marker %ld, during fast motion (> 0.15 spacing/frame) %ld\n", swaps, swap_identity,
              swap_fast);
  for (const auto& [w, n] : swap_where) std::printf("  swap %-70s %ld\n", w.c_str(), n);
  for (const auto& [k, a] : disp_err_list)
    std::printf("  disperr %-50s frames %3.0f (last %3.0f): displacement error %.2f = position %.2f + reference %.2f (means)\n",
                k.c_str(), a[0], a[4], a[1] / a[0], a[2] / a[0], a[3] / a[0]);
  for (const auto& [k, u] : untracked_list)
    std::printf("  untracked %-40s frames %3.0f: filled %.2f px off, moved %.2f px, surround dark %.2f (means)\n", k.c_str(),
                u[0], u[1] / u[0], u[2] / u[0], u[3] / u[0]);
  std::printf("tracked marker-frames by check: count, displacement RMS error of the track | of its field position (px)\n");
  for (const auto& [k, a] : by_check)
  {
    auto& v = by_check_err[k];
    std::sort(v.begin(), v.end());
    const auto pct = [&](double q) { return v.empty() ? 0.f : v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))]; };
    double big = 0;
    for (float e : v) big += e > 2.f ? static_cast<double>(e) * e : 0.0;
    std::printf("  %-22s %7.0f  %.3f | %.3f   track's error p50 %.2f p90 %.2f p99 %.2f, share of its squared error "
                "from errors > 2 px %.0f %%\n",
                k.c_str(), a[0], std::sqrt(a[1] / std::max(1.0, a[0])), std::sqrt(a[2] / std::max(1.0, a[0])), pct(0.5),
                pct(0.9), pct(0.99), 100 * big / std::max(1e-9, a[1]));
  }
  for (const auto& [n, s] : per_class_score)
    std::printf("  class %-20s median %.3f field RMSE %.3f tracked %.2f %% swaps %ld\n", n.c_str(), s.median_error(),
                s.field_marker_rmse(), 100 * s.tracked_fraction(), s.swaps);
  fb.print();
  std::printf("\npipeline CPU time after the reference: %.1f us per frame (%.0f frames/s; a rough figure: bench_tracking "
              "is the measure)\n", 1e6 * process_s / std::max(1L, processed), processed / std::max(1e-9, process_s));
  return 0;
}
