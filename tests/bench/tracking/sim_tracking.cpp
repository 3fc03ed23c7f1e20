// Where the tracking errors come from on simulated episodes: per episode the reference (markers, spurious ones),
// swaps, share of visible markers tracked and field RMSE, and the sums (run by hand).
//   bin/sim_tracking 640|320 EPISODES_PER_CLASS [auto|PROFILE] [slip]
// With `slip`, only the slip classes (translational, rotational slip, rolling), seeds from 50001 as the 320x240
// acceptance run; otherwise every class, class c's seed k = 1000 c + k as the 640x480 one.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>

#include "../../unit/tracking/sim_eval.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/profile.hpp"
#include "tactile/tracking/visualize.hpp"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

using namespace tactile;
using namespace tactile::tracking;

int main(int argc, char** argv) {
  const int size = argc > 1 ? std::atoi(argv[1]) : 640;
  const int per_class = argc > 2 ? std::atoi(argv[2]) : 2;
  const std::string profile = argc > 3 ? argv[3] : "profile";
  const bool slip = argc > 4 && std::string(argv[4]) == "slip";
  sim::SimConfig cfg;
  cfg.sensor = size == 320 ? sim::SensorModel::fv320() : sim::SensorModel::fv640();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  PipelineOptions po;
  if (profile == "profile") {
    po.profile = load_profile(size == 320 ? "fingervision-sim-320" : "fingervision-sim-640");
  } else if (profile != "auto") {
    po.profile = load_profile(profile);
  }
  // Option overrides for experiments: SIM_<NAME>=value.
  const auto env = [](const char* name, auto& v) {
    if (const char* e = std::getenv(name)) v = static_cast<std::decay_t<decltype(v)>>(std::atof(e));
  };
  env("SIM_REF_FRAMES", po.tracker.reference.frames);
  env("SIM_CLEAN_RAYS", po.tracker.reference.clean_edge_rays);
  env("SIM_SITE", po.tracker.reference.lattice.site_fraction);
  env("SIM_CLEAN_RMS", po.tracker.reference.clean_edge_rms);
  env("SIM_REF_MOTION", po.tracker.reference.max_relative_motion);
  env("SIM_REF_MOTION_PX", po.tracker.reference.min_relative_motion_px);
  env("SIM_REF_MOVING", po.tracker.reference.moving_relative_motion);
  env("SIM_REF_MOVING_FRAC", po.tracker.reference.moving_motion_fraction);
  env("SIM_STILL", po.tracker.consistency.still_fraction);
  env("SIM_SPREAD", po.tracker.consistency.spread_factor);
  env("SIM_FLOOR", po.tracker.consistency.floor);
  env("SIM_TRUSTED", po.tracker.consistency.trusted_ncc);
  env("SIM_TRUSTED_EDGE", po.tracker.consistency.trusted_edge);
  env("SIM_EXCUSED_EDGE", po.tracker.consistency.excused_edge);
  env("SIM_CREASE", po.tracker.consistency.crease_ncc);
  env("SIM_CREASE_TOL", po.tracker.consistency.crease_tolerance);
  env("SIM_LOST", po.tracker.consistency.lost_fraction);
  env("SIM_ADOPT_FRAMES", po.tracker.adoption.frames);
  env("SIM_ADOPT_STEADY", po.tracker.adoption.steady_fraction);
  env("SIM_ADOPT_SITE", po.tracker.adoption.site_fraction);
  env("SIM_ADOPT_MOVING_SITE", po.tracker.adoption.moving_site_fraction);
  env("SIM_ADOPT_GEL", po.tracker.adoption.gel_margin);
  env("SIM_ADOPT_STILL", po.tracker.adoption.still_fraction);
  env("SIM_ADOPT_NCC", po.tracker.adoption.moving_ncc);
  env("SIM_ADOPT_CLEAN", po.tracker.adoption.clean_edge_rays);
  env("SIM_ADOPT_RMS", po.tracker.adoption.clean_edge_rms);
  env("SIM_CONTRAST", po.tracker.tracking.min_contrast_fraction);
  env("SIM_SEARCH", po.tracker.tracking.search_fraction);
  env("SIM_GATE", po.tracker.tracking.gate_fraction);
  env("SIM_NEIGHBOUR_NCC", po.tracker.tracking.neighbour_ncc);
  eval::Score total;
  const char* png_dir = std::getenv("SIM_TRACKING_PNG");  // a picture of each episode's reference, if set
  // With SIM_TRACKING_SPLIT: the field error split into what the markers' positions cause and what the choice of
  // markers and the interpolation cause (the field through the true positions of the same markers).
  const bool split = std::getenv("SIM_TRACKING_SPLIT") != nullptr;
  double se_ours = 0, se_truepos = 0, se_capless = 0;
  std::vector<float> err_by[8];  // displacement errors of the field's markers by check (3: weak finds)
  std::vector<float> pos_err, ref_err, ref_err_initial, ref_err_adopted;
  long big_by[8] = {};
  long check_count[8] = {};
  long cells = 0;
  const auto run = [&](EventClass c, uint64_t seed) {
    const auto ep = gen.generate(c, seed);
    const eval::Score s = eval::run_pipeline(ep, gen.options().lead_in_frames, po);
    if (std::getenv("SIM_PRINT_MODEL")) {  // the marker model the tracker used (calibrated or the profile's)
      Pipeline p(po);
      FrameResult r;
      for (size_t f = 0; f < ep.images.size() && !p.tracker().model(); ++f) p.process(ep.images[f], r);
      if (const auto& m = p.tracker().model()) {
        std::printf("seed %llu model: spacing %.2f radius %.2f, %zu sites, gel", static_cast<unsigned long long>(seed),
                    m->spacing, m->radius, m->sites.size());
        for (const auto& q : m->gel.polygon) std::printf(" (%.0f,%.0f)", q.x, q.y);
        std::printf("\n");
      }
    }
    if (split) {
      Pipeline p(po);
      FrameResult r;
      std::vector<int> match;
      std::vector<uint8_t> dumped(1000, 0);
      bool first_scored = true;
      size_t initial_size = 0;
      for (size_t f = 0; f < ep.images.size(); ++f) {
        p.process(ep.images[f], r);
        if (static_cast<int>(f) < gen.options().lead_in_frames || !p.tracker().has_reference()) continue;
        const auto& t = ep.truth[f];
        const auto ref = p.tracker().reference();
        if (match.size() != ref.size()) {
          match.assign(ref.size(), -1);
          for (size_t i = 0; i < ref.size(); ++i) {
            float best = 0.3f * p.tracker().spacing();
            for (size_t j = 0; j < t.marker_ref_px.size(); ++j) {
              const float d = std::hypot(ref[i].x - t.marker_ref_px[j].x, ref[i].y - t.marker_ref_px[j].y);
              if (d < best) best = d, match[i] = static_cast<int>(j);
            }
          }
        }
        if (first_scored) {
          first_scored = false;
          initial_size = ref.size();
          double q = 0;
          int m = 0, big = 0;
          for (size_t i = 0; i < ref.size(); ++i) {
            if (match[i] < 0) continue;
            const auto& tr = t.marker_ref_px[static_cast<size_t>(match[i])];
            const double e = std::hypot(ref[i].x - tr.x, ref[i].y - tr.y);
            q += e * e, ++m, big += e > 0.5;
            if (e > 0.5 && png_dir) {
              const cv::Mat& im = ep.images[2];
              const int x0 = std::clamp(static_cast<int>(tr.x) - 20, 0, im.cols - 40);
              const int y0 = std::clamp(static_cast<int>(tr.y) - 20, 0, im.rows - 40);
              cv::Mat crop;
              cv::cvtColor(im(cv::Rect(x0, y0, 40, 40)), crop, cv::COLOR_GRAY2BGR);
              cv::resize(crop, crop, {}, 6, 6, cv::INTER_NEAREST);
              const auto at = [&](cv::Point2f q2) { return cv::Point2f((q2.x - x0 + 0.5f) * 6, (q2.y - y0 + 0.5f) * 6); };
              cv::circle(crop, at(tr), 4, {255, 0, 0}, -1);
              cv::circle(crop, at(ref[i]), 4, {0, 0, 255}, -1);
              cv::imwrite(std::string(png_dir) + "/refbad_" + std::to_string(seed) + "_" + std::to_string(i) + ".png", crop);
            }
          }
          if (const char* dump = std::getenv("SIM_DUMP_REF")) {
            FILE* df = std::fopen((std::string(dump) + "_" + std::to_string(seed) + ".txt").c_str(), "w");
            for (size_t i = 0; i < ref.size(); ++i) {
              if (match[i] < 0) continue;
              const auto& tr = t.marker_ref_px[static_cast<size_t>(match[i])];
              std::fprintf(df, "%d %.3f %.3f\n", match[i], ref[i].x - tr.x, ref[i].y - tr.y);
            }
            std::fclose(df);
          }
          std::printf("  reference at frame %zu: %zu markers, error RMS %.3f px, %d over 0.5 px\n", f, ref.size(),
                      m ? std::sqrt(q / m) : 0.0, big);
        }
        if (const char* fr = std::getenv("SIM_SNAP_FRAME"); fr && png_dir && std::atoi(fr) == static_cast<int>(f)) {
          // The frame, 3x: tracks (green: within half a spacing of their marker, red: not), true markers (blue).
          cv::Mat img;
          cv::cvtColor(ep.images[f], img, cv::COLOR_GRAY2BGR);
          cv::resize(img, img, {}, 3, 3, cv::INTER_CUBIC);
          for (const auto& q : t.marker_px) cv::circle(img, q * 3, 3, {255, 0, 0}, -1);
          const auto trk2 = p.tracker().tracked();
          const auto pos2 = p.tracker().positions();
          for (size_t i = 0; i < ref.size(); ++i) {
            if (!trk2[i]) continue;
            bool ok = match[i] >= 0 && std::hypot(pos2[i].x - t.marker_px[static_cast<size_t>(match[i])].x,
                                                  pos2[i].y - t.marker_px[static_cast<size_t>(match[i])].y) <
                                           0.5f * p.tracker().spacing();
            cv::circle(img, pos2[i] * 3, 8, ok ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), 1);
            cv::putText(img, std::to_string(i), pos2[i] * 3 + cv::Point2f(6, -6), 0, 0.3, {0, 255, 255}, 1);
          }
          cv::imwrite(std::string(png_dir) + "/snap_" + std::to_string(seed) + "_" + fr + ".png", img);
        }
        if (std::getenv("SIM_SWAPS")) {
          const auto trk2 = p.tracker().tracked();
          const auto pos2 = p.tracker().positions();
          for (size_t i = 0; i < ref.size(); ++i) {
            if (match[i] < 0 || !trk2[i]) continue;
            const auto& tp = t.marker_px[static_cast<size_t>(match[i])];
            const float e = std::hypot(pos2[i].x - tp.x, pos2[i].y - tp.y);
            if (e > 0.5f * p.tracker().spacing())
              std::printf("    swap: frame %zu marker %zu at (%.1f, %.1f), its marker at (%.1f, %.1f), check %s\n", f, i,
                          pos2[i].x, pos2[i].y, tp.x, tp.y, std::string(check_name(p.tracker().checks()[i].check)).c_str());
          }
        }
        const GridSpec grid = GridSpec::from_bounds(r.field.bounds, r.field.rows, r.field.cols);
        const Field truth = interpolate_field(t.marker_ref_px, t.marker_px, {}, grid);
        // The same known markers at their true positions and true rest positions.
        std::vector<cv::Point2f> tref, tpos;
        const auto trk = p.tracker().tracked();
        const auto fpos = p.tracker().field_positions();
        const auto pos = p.tracker().positions();
        std::vector<cv::Point2f> oref, opos;
        const auto checks = p.tracker().checks();
        const auto& ms = p.tracker().markers();
        for (size_t i = 0; i < ref.size(); ++i) {
          if (!checks.empty()) ++check_count[std::min<size_t>(7, static_cast<size_t>(checks[i].check))];
          if (!trk[i] || fpos[i] != pos[i] || match[i] < 0) continue;
          const cv::Point2f tp = t.marker_px[static_cast<size_t>(match[i])];
          const cv::Point2f tr = t.marker_ref_px[static_cast<size_t>(match[i])];
          // The displacement's error (what the field sees), not the position's.
          const float e = std::hypot(pos[i].x - ref[i].x - (tp.x - tr.x), pos[i].y - ref[i].y - (tp.y - tr.y));
          const int kind = ms.weak[i] ? 3 : static_cast<int>(checks[i].check);
          err_by[kind].push_back(e);
          pos_err.push_back(std::hypot(pos[i].x - tp.x, pos[i].y - tp.y));
          ref_err.push_back(std::hypot(ref[i].x - tr.x, ref[i].y - tr.y));
          (i < initial_size ? ref_err_initial : ref_err_adopted).push_back(ref_err.back());
          if (e > 1.f) ++big_by[kind];
          if (e > 1.f && kind == 0 && png_dir && !dumped[i]) {
            // A crop around it, 6x: the true marker (blue), ours (red), its reference (green).
            dumped[i] = 1;
            const int x0 = std::clamp(static_cast<int>(tp.x) - 20, 0, ep.images[f].cols - 40);
            const int y0 = std::clamp(static_cast<int>(tp.y) - 20, 0, ep.images[f].rows - 40);
            cv::Mat crop;
            cv::cvtColor(ep.images[f](cv::Rect(x0, y0, 40, 40)), crop, cv::COLOR_GRAY2BGR);
            cv::resize(crop, crop, {}, 6, 6, cv::INTER_NEAREST);
            const auto at = [&](cv::Point2f q) { return cv::Point2f((q.x - x0 + 0.5f) * 6, (q.y - y0 + 0.5f) * 6); };
            cv::circle(crop, at(tp), 4, {255, 0, 0}, -1);
            cv::circle(crop, at(pos[i]), 4, {0, 0, 255}, -1);
            cv::circle(crop, at(ref[i]), 4, {0, 200, 0}, 1);
            cv::imwrite(std::string(png_dir) + "/big_" + std::to_string(seed) + "_" + std::to_string(i) + "_f" +
                            std::to_string(f) + ".png",
                        crop);
          }
          if (e > 1.f && kind == 0 && std::getenv("SIM_TRACKING_BIG"))
            std::printf("    big: seed %llu frame %zu marker %zu err %.2f residual %.2f spread %.2f score %.2f\n",
                        static_cast<unsigned long long>(seed), f, i, e, checks[i].residual, checks[i].spread,
                        ms.score[i]);
          tref.push_back(t.marker_ref_px[static_cast<size_t>(match[i])]);
          tpos.push_back(t.marker_px[static_cast<size_t>(match[i])]);
          oref.push_back(ref[i]);
          opos.push_back(pos[i]);
        }
        const Field via_true = interpolate_field(tref, tpos, {}, grid);
        const Field capless = interpolate_field(oref, opos, {}, grid);
        if (png_dir && f == 35) {
          // The field's error at frame 35 as arrows x10 over the frame (green), the markers in the field (blue), the
          // others (red).
          cv::Mat img;
          cv::cvtColor(ep.images[f], img, cv::COLOR_GRAY2BGR);
          Field diff = r.field;
          double q = 0;
          for (size_t g = 0; g < diff.size(); ++g) {
            diff.dx[g] -= truth.dx[g], diff.dy[g] -= truth.dy[g];
            q += diff.dx[g] * diff.dx[g] + diff.dy[g] * diff.dy[g];
          }
          ArrowOptions ao;
          ao.scale = 10.f;
          ao.step = 1;
          draw_field_arrows(img, diff, ao);
          for (size_t i = 0; i < ref.size(); ++i) {
            const bool in = trk[i] && fpos[i] == pos[i];
            cv::circle(img, pos[i], 3, in ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 0, 255), -1);
          }
          int cnt[8] = {};
          std::vector<float> res;
          for (const auto& ck : p.tracker().checks()) {
            ++cnt[std::min<int>(7, static_cast<int>(ck.check))];
            if (ck.check == MarkerCheck::Replaced) res.push_back(ck.residual);
          }
          std::sort(res.begin(), res.end());
          if (seed == 4001) {
            const auto ch = p.tracker().checks();
            int shown = 0;
            for (size_t i = 0; i < ref.size() && shown < 12; ++i) {
              if (ch[i].check != MarkerCheck::Replaced || match[i] < 0) continue;
              const auto& tp = t.marker_px[static_cast<size_t>(match[i])];
              const auto& tr = t.marker_ref_px[static_cast<size_t>(match[i])];
              std::printf("    replaced %zu: pos err (%.2f, %.2f) ref err (%.2f, %.2f) residual %.2f spread %.2f fpos-pos (%.2f, %.2f)\n", i,
                          pos[i].x - tp.x, pos[i].y - tp.y, ref[i].x - tr.x, ref[i].y - tr.y, ch[i].residual,
                          ch[i].spread, fpos[i].x - pos[i].x, fpos[i].y - pos[i].y);
              ++shown;
            }
          }
          std::printf("  frame 35 field error RMS %.3f px; checks %d %d %d %d %d %d; replaced residual median %.2f\n",
                      std::sqrt(q / diff.size()), cnt[0], cnt[1], cnt[2], cnt[3], cnt[4], cnt[5],
                      res.empty() ? 0.f : res[res.size() / 2]);
          cv::imwrite(std::string(png_dir) + "/ferr_" + std::to_string(seed) + ".png", img);
        }
        for (size_t g = 0; g < truth.size(); ++g) {
          const auto sq = [&](const Field& a) {
            const double x = a.dx[g] - truth.dx[g], y = a.dy[g] - truth.dy[g];
            return x * x + y * y;
          };
          se_ours += sq(r.field), se_truepos += sq(via_true), se_capless += sq(capless);
        }
        cells += static_cast<long>(truth.size());
      }
    }
    if (png_dir) {
      // The reference (green: a true marker within 0.3 spacings, red: none) over the true rest positions (blue).
      Pipeline p(po);
      size_t f = 0;
      for (; f < ep.images.size() && !p.tracker().has_reference(); ++f) p.process(ep.images[f]);
      cv::Mat img;
      cv::cvtColor(ep.images[f - 1], img, cv::COLOR_GRAY2BGR);
      const auto& t = ep.truth[f - 1];
      for (const auto& q : t.marker_px) cv::circle(img, q, 2, {255, 0, 0}, -1);
      for (const auto& r : p.tracker().reference()) {
        float best = 1e9f;
        for (const auto& q : t.marker_ref_px) best = std::min(best, std::hypot(q.x - r.x, q.y - r.y));
        cv::circle(img, r, 7, best < 0.3f * p.tracker().spacing() ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), 1);
      }
      cv::imwrite(std::string(png_dir) + "/ref_" + std::to_string(seed) + ".png", img);
      // The last frame: visible true markers no track holds (yellow), tracks (green; red: more than half a spacing
      // from every true marker).
      for (; f < ep.images.size(); ++f) p.process(ep.images[f]);
      cv::cvtColor(ep.images.back(), img, cv::COLOR_GRAY2BGR);
      const auto& tl = ep.truth.back();
      const auto pos = p.tracker().positions();
      const auto trk = p.tracker().tracked();
      for (size_t j = 0; j < tl.marker_px.size(); ++j) {
        bool held = false;
        for (size_t i = 0; i < pos.size(); ++i)
          held = held || (trk[i] && std::hypot(pos[i].x - tl.marker_px[j].x, pos[i].y - tl.marker_px[j].y) < 2.f);
        if (tl.marker_visible[j] && !held) {
          cv::circle(img, tl.marker_px[j], 9, {0, 255, 255}, 2);
          // What the localiser makes of it at its true position (relaxed tests, as for a tracked marker).
          DetectorOptions lo = p.tracker().detector().options();
          lo.min_contrast = 1.f;
          lo.min_ncc = 0.05f;
          const auto d = MarkerDetector(lo).refine(ep.images.back(), tl.marker_px[j], 2.f, p.tracker().marker_radius());
          // The reference marker for it (nearest reference position within 0.3 spacings of its rest position).
          int ri = -1;
          const auto ref = p.tracker().reference();
          for (size_t i = 0; i < ref.size(); ++i) {
            if (std::hypot(ref[i].x - tl.marker_ref_px[j].x, ref[i].y - tl.marker_ref_px[j].y) < 0.3f * p.tracker().spacing())
              ri = static_cast<int>(i);
          }
          float nearest = 1e9f;
          for (size_t i = 0; i < ref.size(); ++i)
            nearest = std::min(nearest, std::hypot(ref[i].x - tl.marker_ref_px[j].x, ref[i].y - tl.marker_ref_px[j].y));
          float hole = 1e9f;
          for (const auto& h : p.tracker().adoption().hole_sites())
            hole = std::min(hole, std::hypot(h.x - tl.marker_ref_px[j].x, h.y - tl.marker_ref_px[j].y));
          std::string state = "not in the reference (nearest reference marker " + std::to_string(nearest) +
                              " px, hole " + std::to_string(hole) + " px)";
          if (ri >= 0) {
            const auto& ck = p.tracker().checks()[static_cast<size_t>(ri)];
            char b[160];
            std::snprintf(b, sizeof b, "reference %d: %s, at (%.1f, %.1f), residual %.2f spread %.2f", ri,
                          std::string(check_name(ck.check)).c_str(), pos[static_cast<size_t>(ri)].x,
                          pos[static_cast<size_t>(ri)].y, ck.residual, ck.spread);
            state = b;
          }
          std::printf("  untracked visible marker %zu at (%.1f, %.1f): %s ncc %.2f contrast %.1f; %s\n", j,
                      tl.marker_px[j].x, tl.marker_px[j].y, d ? "found" : "not found", d ? d->score : 0.f,
                      d ? d->contrast : 0.f, state.c_str());
        }
      }
      for (size_t i = 0; i < pos.size(); ++i) {
        if (!trk[i]) continue;
        float best = 1e9f;
        for (const auto& q : tl.marker_px) best = std::min(best, std::hypot(q.x - pos[i].x, q.y - pos[i].y));
        cv::circle(img, pos[i], 6, best < 0.5f * p.tracker().spacing() ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), 1);
      }
      cv::imwrite(std::string(png_dir) + "/last_" + std::to_string(seed) + ".png", img);
    }
    std::printf("%-18s seed %6llu  frames %3ld  spurious %2ld  swaps %3ld  tracked %6.2f %%  field %.3f px  %s\n",
                std::string(event_name(c)).c_str(), static_cast<unsigned long long>(seed), s.frames,
                s.spurious_reference, s.swaps, 100.0 * s.tracked_fraction(), s.field_marker_rmse(),
                ep.script.description.c_str());
    total.add(s);
  };
  if (slip) {
    uint64_t seed = 50'000;
    const char* only = std::getenv("SIM_ONLY");
    for (int k = 0; k < per_class; ++k)
      for (EventClass c : {EventClass::TranslationalSlip, EventClass::RotationalSlip, EventClass::Rolling}) {
        ++seed;
        if (!only || std::strtoull(only, nullptr, 10) == seed) run(c, seed);
      }
  } else {
    const char* only = std::getenv("SIM_ONLY");  // one seed
    for (int c = 0; c < kNumEventClasses; ++c)
      for (int k = 1; k <= per_class; ++k) {
        const uint64_t seed = 1000 * static_cast<uint64_t>(c) + static_cast<uint64_t>(k);
        if (!only || std::strtoull(only, nullptr, 10) == seed) run(static_cast<EventClass>(c), seed);
      }
  }
  if (split && cells) {
    std::printf("field RMSE: ours %.3f px; the same markers' true positions %.3f px; ours without the cap %.3f px\n",
                std::sqrt(se_ours / cells), std::sqrt(se_truepos / cells), std::sqrt(se_capless / cells));
  }
  if (split) {
    const auto rms = [](const std::vector<float>& v) {
      double q = 0;
      for (float e : v) q += e * e;
      return v.empty() ? 0.0 : std::sqrt(q / v.size());
    };
    std::printf("  field markers: position error RMS %.3f px, reference error RMS %.3f px (initial %zu: %.3f, adopted "
                "%zu: %.3f)\n", rms(pos_err), rms(ref_err), ref_err_initial.size(), rms(ref_err_initial),
                ref_err_adopted.size(), rms(ref_err_adopted));
    std::printf("  checks:");
    for (int k = 0; k < 8; ++k) std::printf(" %ld", check_count[k]);
    std::printf("\n");
    const char* names[8] = {"tracked", "filled", "replaced", "weak", "trusted", "kept", "?", "?"};
    for (int k = 0; k < 8; ++k) {
      if (err_by[k].empty()) continue;
      double sq = 0;
      for (float e : err_by[k]) sq += e * e;
      std::printf("  field markers %-8s %7zu  RMS error %.3f px, over 1 px %ld\n", names[k], err_by[k].size(),
                  std::sqrt(sq / err_by[k].size()), big_by[k]);
    }
  }
  std::printf("total: frames %ld, median %.3f px (p90 %.3f), field RMSE %.3f px, tracked %.3f %%, swaps %ld, spurious "
              "reference markers %ld, non-ok frames %ld\n",
              total.frames, total.median_error(), total.percentile_error(0.9), total.field_marker_rmse(),
              100.0 * total.tracked_fraction(), total.swaps, total.spurious_reference, total.bad_status);
  return 0;
}
