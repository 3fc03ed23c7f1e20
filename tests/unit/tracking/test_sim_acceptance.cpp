// Tracking scored on simulated episodes with ground truth (tactile::sim). The acceptance targets
// are median marker position error <= 0.1 px, field RMSE <= 0.25 px, >= 99 % of visible markers tracked
// and zero identity swaps over 10,000 frames of slip sequences. All four are met and asserted at 320x240 (201 slip
// episodes, 10,050 frames: 0.063 px, 0.144 px, 99.57 %, 0 swaps) and at 640x480 (the 21 episodes of
// AllClassesAt640Typical, the first 3 of each class: 0.062 px, 0.234 px, 99.11 %, 0; the 70 of
// SeventyEpisodesAt640Typical: 0.063 px, 0.201 px, 99.46 %, 0), 2026-12-22 (see docs/tracking.md).
// Definitions (sim_eval.hpp): "visible" is the simulator's FrameTruth::marker_visible (at least half of
// the dot over a scene brighter than its ink, not missing, glared, shadowed or outside the image); field
// RMSE is against interpolate_field of all true markers on the same grid; a swap is a tracked marker more
// than half a spacing from its true marker.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sim_eval.hpp"
#include "tactile/sim/episode.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
void print(const char* what, const eval::Score& s) {
  std::printf(
      "%s: frames %ld, median error %.3f px (p90 %.3f, p99 %.3f), field RMSE %.3f px vs true markers' field "
      "(%.3f vs the simulator's field, %.3f vs its noise-free field), "
      "tracked %.3f %% of visible, swaps %ld, spurious reference markers %ld, non-ok frames %ld "
      "(targets: median <= 0.1, field RMSE <= 0.25, tracked >= 99 %%, swaps 0)\n",
      what, s.frames, s.median_error(), s.percentile_error(0.9), s.percentile_error(0.99), s.field_marker_rmse(),
      s.field_rmse(), s.field_clean_rmse(), 100.0 * s.tracked_fraction(), s.swaps, s.spurious_reference, s.bad_status);
}

// The pipeline scored on the 640x480 typical (mono8) episodes of every class, seeds 1..per_class of each (class c's
// seed k is 1000 c + k).
eval::Score score_640(uint64_t per_class) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  eval::Score total;
  for (int c = 0; c < kNumEventClasses; ++c)
    for (uint64_t seed = 1; seed <= per_class; ++seed)
      total.add(eval::run_pipeline(gen.generate(static_cast<EventClass>(c), 1000 * static_cast<uint64_t>(c) + seed),
                                   gen.options().lead_in_frames));
  return total;
}

// Runs a fresh pipeline over an episode and calls fn(field, truth) for every frame of the labelled window.
template <typename Fn>
void for_each_window_field(const sim::Episode& ep, Fn fn) {
  Pipeline p;
  FrameResult r;
  for (size_t f = 0; f < ep.images.size(); ++f) {
    p.process(ep.images[f], r);
    if (static_cast<int>(f) >= ep.window_begin) fn(r.field, ep.truth[f]);
  }
}
}  // namespace

TEST(SimRegression, AllClassesAt640Typical) {
  const eval::Score total = score_640(3);
  print("640x480 typical, 7 classes x 3", total);
  // Seen 2026-12-22 with the radial edges' second round only when the first moved 0.2 px: median 0.062 px, field RMSE
  // 0.293 px, 97.607 % tracked, 0 swaps.
  // Seen 2026-12-22 with tracks the consistency check would replace kept in the field when their blob shows their
  // marker's clean edge circle (trusted_edge_radius 0.03): median 0.062 px, field RMSE 0.294 px, 97.599 %, 0 swaps.
  // Seen 2026-12-22 with tracks on a scene dot whose edge radius is not their marker's no longer kept for moving with the
  // gel (kept_edge_radius 0.1): median 0.062 px, field RMSE 0.300 px, 97.599 % tracked, 0 swaps.
  // Seen 2026-12-22 with lost markers re-acquired by the relaxed tests when their edge fits a circle (relaxed_edge_rms
  // 0.06): median 0.062 px, field RMSE 0.315 px, 97.60 % tracked, 0 swaps.
  // Seen 2026-12-22 with the radial edges after the disc fit (DetectorOptions::radial_edges; a checkered box behind the
  // gel had biased the fit's plane background by 2-6 px): median 0.062 px (p90 0.328 -> 0.143, p99 2.18 -> 0.86), field
  // RMSE 0.315 px, 97.42 % tracked, 0 swaps.
  // Seen 2026-12-22 with the crease search, the re-admission and the relaxed tracking merged with the wide search and
  // the coherent bands: median 0.067 px, field RMSE 0.420 px, 96.83 % tracked, 0 swaps.
  // Seen 2026-12-22 with markers tracked in the last frame found again by the relaxed tests when touched by dark clutter
  // (relaxed_tracking; left out of the field and of their neighbours' fits): median 0.067 px, field RMSE 0.499 px,
  // 96.81 % tracked, 0 swaps.
  // Seen 2026-12-22 with steady reference candidates one lattice step from a lattice member re-admitted
  // (readmit_fraction 0.1; corners and outer-ring markers beside a hidden one were dropped): median 0.067 px, field
  // RMSE 0.499 px, 95.63 % tracked, 0 swaps, 2 spurious reference markers.
  // Seen 2026-12-22 with markers that crossed a crease searched where their found neighbours' own displacements put
  // them and kept when displaced like one side's (neighbour_ncc 0.9): median 0.067 px, field RMSE 0.505 px, 94.57 %
  // tracked, 0 swaps.
  // Seen 2026-12-22 with tracks far off their neighbours' fit kept when at least 2 of their 12 nearest move with them
  // (coherent_neighbours 2, coherent_px 4; a band of markers under a rolling edge): median 0.067 px, field RMSE
  // 0.445 px, 94.57 % tracked, 0 swaps, 2 spurious reference markers.
  // Seen 2026-12-22 with the wide search for lost markers far from their neighbours' fit (wide_fraction 0.75,
  // wide_ncc 0.93, wide_frames 3; stable seed 3002's marker under a screwdriver tip, 23 px off the fit, is tracked
  // again: that episode 1.297 -> 0.362 px): median 0.067 px, field RMSE 0.462 px, 94.53 % tracked, 0 swaps,
  // 2 spurious reference markers.
  // Seen 2026-12-22 with adopted rest positions required on their lattice site (lattice_fraction, as the reference
  // markers): median 0.067 px, field RMSE 0.536 px, 94.51 % tracked, 0 swaps, 2 spurious reference markers.
  // Seen 2026-12-22 with markers of the lattice's holes adopted after 5 steady frames (adopt_fast_frames 5, their
  // rest estimates within adopt_fast_px 0.5 px of their mean; 10 frames before): median 0.067 px, field RMSE
  // 0.537 px, 94.53 % tracked, 0 swaps, 2 spurious reference markers.
  // Seen 2026-12-21 with well-correlated tracks kept in the field off their neighbours' fit (trusted_ncc 0.9; the
  // three changes before, for thin edges: 0.600 -> 0.599 px): median 0.066 px, field RMSE 0.559 px, 93.23 %,
  // 0 swaps.
  // Seen 2026-12-21 with the adoption up to 2 px of neighbour displacement (adopt_still_px): median 0.066 px, field
  // RMSE 0.600 px, 93.23 % tracked, 0 swaps.
  // Seen 2026-12-21 with reference markers off their lattice site replaced or dropped (lattice_fraction 0.15):
  // median 0.067 px, field RMSE 0.604 px, 93.03 % tracked, 0 swaps, 2 spurious reference markers (was 29).
  // Seen 2026-12-12 after the training set gained ceramic_tile and plastic_lid (48e9dab; the same seeds now draw
  // other objects, so these are other episodes, not a better tracker): median 0.067 px, field RMSE 0.611 px,
  // 92.99 % tracked, 0 swaps. On the previous 16 objects (the figures below): 1.046 px, 93.04 %, 2.
  // Seen 2026-12-12 with lost tracks verified where their neighbours put them (TrackerOptions::verify_lost), kept
  // ones in the field: median 0.069 px, field RMSE 1.046 px, 93.04 % tracked, 2 swapped marker-frames in 1050
  // frames (kept ones left out of the field: 0.069, 1.061, 93.04 %, 2; before the verification, with
  // markers adopted into the reference later: 0.069, 1.079, 92.96 %, 2; before that, with the field made by the
  // spline through the measured markers only: 0.069, 1.081, 90.64 %, 2; before that, with the tracker's fills in
  // the field: 0.069, 1.186, 90.64 %, 2; with the sub-pixel disc fit
  // before the still-patch test: 0.069, 1.21, 90.6 %, 5; the correlation peak before it: 0.189, 1.27, 89.7 %, 7;
  // the tracker before the lattice completion and lost-track check: 0.189, 1.61, 88.6 %, 121).
  EXPECT_LE(total.median_error(), 0.1);  // the target
  // The field of the true markers visible in each frame, perfectly tracked, is 0.122 px from the field of all true
  // markers on these episodes (diag_tracking 640 3, "floor"; 0.288 px on the episodes before 48e9dab).
  // 2026-12-22, holes adopted on a moving gel and beyond the lattice's edge (adopt_moving_frames, adopt_outer), on
  // 0a90a0d: field RMSE 0.403 px, 97.70 % tracked, 0 swaps (before: 0.420 px, 96.83 %).
  // Seen 2026-12-22, the day's changes merged (radial edges, edge-tested re-acquisition, edge radii; adoption on a
  // moving gel and beyond the lattice's edge): median 0.062 px, field RMSE 0.280 px, 98.295 % tracked, 0 swaps.
  // 2026-12-22 (session 10): reference repair at rest, adoption on the last steady estimates, excused tracks on a spot
  // of another edge radius replaced, no trust over the fit without a clean reference edge, relaxed tracks in the
  // field: 0.062 px, 0.253 px, 98.353 %, 0.
  // 2026-12-22, branch tracked (relaxed tests with clean edge circles: edge_ncc, edge_contrast, relaxed_near_fraction;
  // holes on their lattice site adopted after 3 frames, adopt_near_frames): field RMSE 0.250 px, 99.108 % tracked, 0
  // swaps (before: 0.267 px, 98.353 %). Both merged: 0.062 px, 0.234 px, 99.108 %, 0 swaps.
  EXPECT_LE(total.field_marker_rmse(), 0.25);  // the targets
  EXPECT_GE(total.tracked_fraction(), 0.99);
  EXPECT_LE(total.swaps, 0);
}

TEST(SimRegression, SeventyEpisodesAt640Typical) {
  // The targets at 640x480 (the pipeline's default sensor) on a sample large enough for them: 7 classes x 10
  // episodes (3500 frames; the first 3 of each class are AllClassesAt640Typical's 21, harder than the rest).
  // 2026-12-22: 0.063 px, 0.201 px, 99.456 %, 0 swaps.
  const eval::Score total = score_640(10);
  print("640x480 typical, 7 classes x 10", total);
  EXPECT_GE(total.frames, 3500);
  EXPECT_LE(total.median_error(), 0.1);        // the targets
  EXPECT_LE(total.field_marker_rmse(), 0.25);
  EXPECT_GE(total.tracked_fraction(), 0.99);
  EXPECT_LE(total.swaps, 0);
}

TEST(SimRegression, TenThousandSlipFramesAt320) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv320();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  const EventClass slips[] = {EventClass::TranslationalSlip, EventClass::RotationalSlip, EventClass::Rolling};
  eval::Score total;
  uint64_t seed = 50'000;
  while (total.frames < 10'000) {
    for (EventClass c : slips) {
      const auto ep = gen.generate(c, ++seed);
      total.add(eval::run_pipeline(ep, gen.options().lead_in_frames));
    }
  }
  print("320x240 typical, slip classes", total);
  // Seen 2026-12-22 with the radial edges' second round only when the first moved 0.2 px: 0.063 px (p90 0.121), 0.167
  // px, 99.002 % tracked, 0 swaps.
  // Seen 2026-12-22 with trusted_edge_radius 0.03: 0.066 px, 0.168 px, 99.001 % tracked, 0 swaps.
  // Seen 2026-12-22 with kept_edge_radius 0.1: 0.066 px, 0.174 px, 99.001 % tracked, 0 swaps.
  // Seen 2026-12-22 with lost markers re-acquired by the relaxed tests when their edge fits a circle (relaxed_edge_rms
  // 0.06): 0.066 px, 0.174 px, 99.002 % tracked, 0 swaps: all four targets met at 320x240 (without the edge test:
  // 99.00 %, 1 swap).
  // Seen 2026-12-22 with the radial edges after the disc fit (DetectorOptions::radial_edges): 0.066 px (p90 0.192 ->
  // 0.129, p99 1.030 -> 0.333), 0.175 px, 98.87 %, 0 swaps (seed 50072's track no longer settles on the scene spot).
  // Seen 2026-12-22 with all of this day's changes merged: 0.063 px, 0.230 px, 98.77 %, 1 swap.
  // Seen 2026-12-22 with markers tracked in the last frame found again by the relaxed tests (relaxed_tracking): 0.063 px
  // (p99 0.948 -> 1.030), 0.230 px, 98.77 %, 1 swap.
  // Seen 2026-12-22 with steady reference candidates one lattice step from a lattice member re-admitted
  // (readmit_fraction 0.1): 0.062 px, 0.230 px, 97.97 %, 1 swap, 33 spurious reference markers (0.15 spacings instead:
  // 97.98 %, 37 spurious).
  // Seen 2026-12-22 with markers that crossed a crease (a thin edge or a cylinder pressed into the gel pushes its two
  // sides apart; sliding, rolling or twisting it passes over markers, which flip sides in a frame) searched where
  // their found neighbours' own displacements put them and kept when displaced like one side's (neighbour_ncc 0.9):
  // 0.062 px, 0.229 px (the 0.25 met), 97.67 %, 1 swap (seed 50072, as before).
  // Seen 2026-12-22 with tracks far off their neighbours' fit kept when at least 2 of their 12 nearest move with them
  // (coherent_px 4, x width/640): 0.062 px, 0.257 px, 97.63 %, 1 swap, 32 spurious reference markers (coherent_px
  // 1.5 / 6: 0.267 / 0.256 px, 1 swap).
  // Seen 2026-12-22 with the wide search for lost markers far from their neighbours' fit: 0.062 px, 0.268 px,
  // 97.59 %, 1 swap, 32 spurious reference markers. Without the limit of the excused offset (3 x the neighbours'
  // residuals) 18 swaps (scene spots 0.65 spacings from hidden markers' fits on gently slipping patches); with it
  // and wide_ncc 0.9, 0.266 px and 3 (a correct take in seed 50128 changed that episode's later course: a track
  // of a twist's release was excused onto a scene spot 9 px from its marker for 2 frames).
  // Seen 2026-12-22 with adopted rest positions required on their lattice site: 0.062 px, 0.274 px, 97.58 %, 1 swap,
  // 32 spurious reference markers (scene spots 0.3-0.4 spacings from a marker's site no longer adopted).
  // Seen 2026-12-22 with markers of the lattice's holes adopted after 5 steady frames (adopt_fast_frames 5, within
  // 0.5 px): 0.062 px, 0.275 px, 97.59 %, 1 swap, 35 spurious reference markers (was 34). Adopted after 5 frames
  // with the 1 px test of the 10-frame adoption instead: 97.68 %, 37 swaps (seeds 50053, 50067: scene-biased spots
  // 2-3 px from their marker, drifting 0.6-1 px over those frames, adopted and then left on the scene).
  // Seen 2026-12-21 with well-correlated tracks kept in the field off their neighbours' fit (trusted_ncc 0.9; the
  // changes before, for thin edges: 0.294 -> 0.293 px): 0.062 px, 0.279 px, 97.06 %, 1 swap.
  // Seen 2026-12-21 with the adoption up to 2 px of neighbour displacement: 0.062 px, 0.294 px, 97.06 %, 1 swap.
  // Seen 2026-12-21 with that verification limited to tracks their neighbours surround: 0.062 px, 0.294 px,
  // 96.95 %, 1 swap (seed 50072, a rolling episode's last frame; 640x480 unchanged).
  // Seen 2026-12-21 with tracks excused by their neighbours' spread verified when they do not move with the gel
  // (re-found only): median 0.062 px, field RMSE 0.294 px, 96.95 % tracked, 2 swaps (640x480 unchanged).
  // Seen 2026-12-21 with the lost-track verification preferring a track that moves with the gel over a worse blob
  // at its neighbours' fit: median 0.062 px, field RMSE 0.298 px, 96.95 % tracked, 19 swaps (640x480 unchanged).
  // Seen 2026-12-21 with reference markers off their lattice site replaced or dropped (lattice_fraction 0.15; 57
  // of the 84 swapped marker-frames were tracks of scene spots taken into the reference 0.2-0.3 spacings from a
  // marker the detector had missed): median 0.062 px, field RMSE 0.300 px, 96.95 % tracked, 31 swaps, 34 spurious
  // reference markers (was 535).
  // Seen 2026-12-12 after the training set gained ceramic_tile and plastic_lid (48e9dab; other episodes): median
  // 0.062 px, field RMSE 0.327 px, 96.85 % tracked, 84 swapped marker-frames (the new large slippery flats slide
  // fast across the gel). On the previous 16 objects (the figures below): 0.360 px, 96.78 %, 17.
  // Seen 2026-12-12 with lost tracks verified where their neighbours put them, kept ones in the field: median
  // 0.063 px, field RMSE 0.360 px, 96.78 % tracked, 17 swapped marker-frames in 10,050 frames (kept ones left out
  // of the field: 0.063, 0.369, 96.78 %, 17; before the verification, with markers adopted into the
  // reference later: 0.063, 0.388, 96.69 %, 17; before that, with the field made by the spline through the
  // measured markers only: 0.063, 0.389, 95.69 %, 21; before that, with the tracker's
  // fills in the field: 0.063, 0.436, 95.69 %, 21; with the sub-pixel disc fit before the still-patch test:
  // 0.063, 0.44, 95.7 %, 22; the correlation peak before it: 0.124, 0.50, 95.8 %, 32; the tracker before that:
  // 0.123, 0.55, 94.2 %, 426).
  EXPECT_GE(total.frames, 10'000);
  // 2026-12-22, holes adopted on a moving gel and beyond the lattice's edge, on 0a90a0d: field RMSE 0.228 px, 99.05 %
  // tracked, 1 swap (before: 0.230 px, 98.77 %, 1).
  EXPECT_LE(total.swaps, 0);  // the target
  // Seen 2026-12-22, the day's changes merged: 0.063 px, 0.163 px, 99.257 % tracked, 0 swaps (re-acquisition with 16
  // agreeing rays or more; with any number, 1 swap: a blob at the image's edge with 13).
  EXPECT_GE(total.tracked_fraction(), 0.99);    // the target (99.257 %)
  EXPECT_LE(total.median_error(), 0.1);         // the target
  EXPECT_LE(total.field_marker_rmse(), 0.155);  // the target is 0.25 (0.144 px, 2026-12-22, both merged)
}

// A track that drifts onto a marker-sized dark dot of the scene behind an untouched gel inflates its
// neighbours' fit residuals, which then excused it; on a still patch the neighbours' own displacements are the
// scale now (tracker.cpp, check_consistency). The episode the dataset tool made as window 14415405970037625875
// (noncontact, no object; training objects, 640x480 typical bgr8, scene seed 1): the true displacement stays
// below 0.9 px; the tracked field reached 11.05 px before, 5.28 px after (seen 2026-12-12).
TEST(SimRegression, UntouchedGelDoesNotFollowTheScene) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  sim::EpisodeGenerator gen(cfg);
  const auto ep = gen.generate(EventClass::Noncontact, 14415405970037625875ULL);
  ASSERT_NE(ep.script.description.find("absent"), std::string::npos) << ep.script.description;
  float worst = 0.f;
  for_each_window_field(ep, [&](const Field& field, const sim::FrameTruth&) {
    for (size_t c = 0; c < field.size(); ++c) worst = std::max(worst, std::hypot(field.dx[c], field.dy[c]));
  });
  std::printf("untouched gel, noncontact episode: largest tracked displacement %.2f px (before the still-patch test "
              "11.05 px; truth < 0.9 px)\n", worst);
  EXPECT_LT(worst, 7.f);
}

// Single episodes of the 320x240 slip run whose swaps were found and removed (docs/tracking.md, "The swaps of the
// new episodes"): seed 50065, a scene spot beside a corner marker taken into the reference for it (40 swapped
// marker-frames before TrackerOptions::lattice_fraction); seed 50053, a correct track in a steep twist, judged
// lost, moved onto a dark spot of the scene where its neighbours' fit put it (20 before the verification preferred
// a track moving with the gel over a worse blob at the fit); seed 50092, a track sliding with scene clutter, 13 px
// off its neighbours' fit but excused by their spread in the steep twist (15 before such tracks not moving with the
// gel were verified too); seed 50005, a correct track at the image's left edge moved by that verification onto a
// dark spot where the extrapolated fit of its neighbours put it (1, before it was limited to surrounded tracks).
TEST(SimRegression, SlipEpisodesOnceSwappedKeepTheirIdentities) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv320();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  for (uint64_t seed : {50065, 50053, 50092, 50005}) {
    const auto ep = gen.generate(EventClass::RotationalSlip, seed);
    const auto s = eval::run_pipeline(ep, gen.options().lead_in_frames);
    std::printf("rotational slip seed %llu: swaps %ld, field RMSE %.3f px\n", static_cast<unsigned long long>(seed),
                s.swaps, s.field_marker_rmse());
    EXPECT_EQ(s.swaps, 0) << "seed " << seed;
  }
}

// Stable contacts of thin-edge objects that the shipped classifier read as slip (docs/tracking.md, "Thin edges
// pressed into the gel"): the largest error of the tracked field against the true markers' field over the
// labelled window. Training objects, 640x480 typical bgr8, scene seed 1 (`tactile-sim describe -c stable SEED
// --fields`). box_edge 2.1 N, seed 8448849753441664617: a correct track beside the edge, judged lost against a
// quadratic fit of neighbours in two columns only (its own column untracked), was "re-found" on a checker corner
// of the box 12 px off: one frame at 13.97 px (6.16 px after local fits dropped their ill-posed quadratics).
// box_edge 4.1 N, seed 506293082734775363: a track recovered onto the tip of a dark stick of the scene beside its
// (hidden) marker slid with it at about 1 px per frame, excused by its neighbours' residuals in the steep field
// beside the edge (8 px): 16.02 px in the last frame, 14.98 px since a track sliding over a still gel is not
// excused (TrackerOptions::drift_frames; lost once, it is re-found on the same stick, so not far less).
TEST(SimRegression, ThinEdgeStableContactsHaveNoSpikes) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  sim::EpisodeGenerator gen(cfg);
  struct Case {
    uint64_t seed;
    float bound;  // px
  };
  for (const Case c : {Case{8448849753441664617ULL, 9.f}, Case{506293082734775363ULL, 15.5f}}) {
    const auto ep = gen.generate(EventClass::Stable, c.seed);
    float worst = 0.f;
    for_each_window_field(ep, [&](const Field& field, const sim::FrameTruth& t) {
      const Field truth = interpolate_field(t.marker_ref_px, t.marker_px, {},
                                            GridSpec::from_bounds(field.bounds, field.rows, field.cols));
      for (size_t g = 0; g < field.size(); ++g)
        worst = std::max(worst, std::hypot(field.dx[g] - truth.dx[g], field.dy[g] - truth.dy[g]));
    });
    std::printf("stable seed %llu (%s): largest field error over the window %.2f px\n",
                static_cast<unsigned long long>(c.seed), ep.script.description.c_str(), worst);
    EXPECT_LT(worst, c.bound) << "seed " << c.seed;
  }
}
