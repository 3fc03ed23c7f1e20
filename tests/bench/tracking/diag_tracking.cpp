// Diagnostic (run by hand: bin/diag_tracking [320|640] [episodes per class] [slip]): where the tracking
// pipeline's errors come from on simulated episodes, against the simulator's ground truth. Environment:
// DIAG_RENDER=clean|flat|worst, DIAG_NOISE=sigma change the rendering; DIAG_FIT, DIAG_POLISH, DIAG_MIN_NCC,
// DIAG_GATE, DIAG_LOST, DIAG_SEARCH, DIAG_OUTLIER, DIAG_QUAD, DIAG_COMPLETE, DIAG_REFMOTION, DIAG_REFMISS
// the detector's and tracker's options, DIAG_SMOOTH the interpolation's smoothing; DIAG_CLASS=name one event class; DIAG_TRACE=1 prints every frame's
// status and counts.
//  - reference: true visible markers missing from it, spurious reference markers;
//  - tracked % of visible, broken down by why a visible marker was not tracked;
//  - position error by condition (clutter around the dot, object behind it, seen fraction), bias vs noise;
//  - swaps (a track more than half a spacing from its marker): where and why;
//  - field RMSE split into the part the position errors make and the part the missing markers make.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "../../unit/tracking/sim_eval.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/interpolate.hpp"
#include "tactile/tracking/pipeline.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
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
  sim::EpisodeGenerator gen(cfg);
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
  uint64_t seed = slip_only ? 50'000 : 0;
  for (int k = 0; k < per_class; ++k) {
    for (EventClass c : classes) {
      const uint64_t s = slip_only ? ++seed : 1000 * static_cast<uint64_t>(c) + static_cast<uint64_t>(k) + 1;
      const auto ep = gen.generate(c, s);
      PipelineOptions po;
      if (const char* v = std::getenv("DIAG_POLISH")) po.detector.polish = std::atoi(v) != 0;
      if (const char* v = std::getenv("DIAG_FIT")) po.detector.subpixel_fit = std::atoi(v) != 0;
      if (const char* v = std::getenv("DIAG_SMOOTH")) po.interpolation.smoothing = std::atof(v);
      if (const char* v = std::getenv("DIAG_MIN_NCC")) po.detector.min_ncc = static_cast<float>(std::atof(v));
      if (const char* v = std::getenv("DIAG_LOST")) po.tracker.lost_fraction = static_cast<float>(std::atof(v));
      if (const char* v = std::getenv("DIAG_GATE")) po.tracker.gate_fraction = static_cast<float>(std::atof(v));
      if (const char* v = std::getenv("DIAG_SEARCH")) po.tracker.search_fraction = static_cast<float>(std::atof(v));
      if (const char* v = std::getenv("DIAG_OUTLIER")) po.tracker.outlier_px = static_cast<float>(std::atof(v));
      if (const char* v = std::getenv("DIAG_QUAD")) po.tracker.quadratic_fits = std::atoi(v) != 0;
      if (const char* v = std::getenv("DIAG_COMPLETE")) po.tracker.complete_lattice = std::atoi(v) != 0;
      if (const char* v = std::getenv("DIAG_REFMOTION"))
        po.tracker.max_reference_motion = static_cast<float>(std::atof(v));
      if (const char* v = std::getenv("DIAG_REFMISS"))
        po.tracker.max_reference_misses = static_cast<float>(std::atof(v));
      Pipeline p(po);
      FrameResult r;
      std::vector<int> match;
      eval::Score sc;
      std::vector<double> mx, my, mxx, myy;
      std::vector<int> cnt;
      for (size_t f = 0; f < ep.images.size(); ++f) {
        p.process(ep.images[f], r);
        if (static_cast<int>(f) < lead_in || !p.tracker().has_reference()) continue;
        const auto& t = ep.truth[f];
        const auto ref = p.tracker().reference();
        const auto pos = p.tracker().positions();
        const auto trk = p.tracker().tracked();
        const float spacing = p.tracker().spacing();
        eval::Output o{ref, pos, trk, &r.field, r.stats.status == TrackingStatus::Ok};
        const bool first = match.size() != ref.size();
        eval::score_frame(t, o, spacing, match, sc);
        if (first) {
          spurious += std::count(match.begin(), match.end(), -1);
          mx.assign(ref.size(), 0);
          my = mxx = myy = mx;
          cnt.assign(ref.size(), 0);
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
          if (swapped) {
            ++swaps;
            if (std::getenv("DIAG_TRACE"))
              std::printf("  swap: seed %llu f %zu track %d at (%.1f, %.1f) true (%.1f, %.1f) error %.2f\n",
                          static_cast<unsigned long long>(s), f, i, pos[static_cast<size_t>(i)].x,
                          pos[static_cast<size_t>(i)].y, t.marker_px[j].x, t.marker_px[j].y, e);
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
  for (const auto& [n, s] : per_class_score)
    std::printf("  class %-20s median %.3f field RMSE %.3f tracked %.2f %% swaps %ld\n", n.c_str(), s.median_error(),
                s.field_marker_rmse(), 100 * s.tracked_fraction(), s.swaps);
  return 0;
}
