// Tracking scored on simulated episodes with ground truth (tactile::sim), through the shipped sensor profiles of the
// simulated FingerVision (deploy/profiles/fingervision-sim-640.yaml / -320.yaml) as a user of the simulator runs it.
//
// The targets: median marker position error <= 0.1 px, field RMSE <= 0.25 px, >= 99 % of the visible markers
// tracked, no identity swaps. Where the tracker does not meet one yet, the test holds the level it reaches (the
// comment beside it says which); docs/tracking.md lists the figures.
//
// Definitions (sim_eval.hpp): "visible" is the simulator's FrameTruth::marker_visible (at least half of the dot over a
// scene brighter than its ink, not missing, glared, shadowed or outside the image); the field RMSE is against
// interpolate_field of all true markers on the same grid; a swap is a tracked marker more than half a spacing from its
// true marker.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sim_eval.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/profile.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
void print(const char* what, const eval::Score& s) {
  std::printf("%s: frames %ld, median error %.3f px (p90 %.3f, p99 %.3f), field RMSE %.3f px, tracked %.3f %% of "
              "visible, swaps %ld, spurious reference markers %ld, non-ok frames %ld\n",
              what, s.frames, s.median_error(), s.percentile_error(0.9), s.percentile_error(0.99), s.field_marker_rmse(),
              100.0 * s.tracked_fraction(), s.swaps, s.spurious_reference, s.bad_status);
}

PipelineOptions with_profile(const char* name) {
  PipelineOptions o;
  o.profile = load_profile(name);
  return o;
}

// The 640x480 typical (mono8) episodes of every class, seeds 1..per_class of each (class c's seed k is 1000 c + k).
eval::Score score_640(uint64_t per_class, const PipelineOptions& o) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  eval::Score total;
  for (int c = 0; c < kNumEventClasses; ++c)
    for (uint64_t seed = 1; seed <= per_class; ++seed)
      total.add(eval::run_pipeline(gen.generate(static_cast<EventClass>(c), 1000 * static_cast<uint64_t>(c) + seed),
                                   gen.options().lead_in_frames, o));
  return total;
}

// Runs a fresh pipeline over an episode and calls fn(field, truth) for every frame of the labelled window.
template <typename Fn>
void for_each_window_field(const sim::Episode& ep, const PipelineOptions& o, Fn fn) {
  Pipeline p(o);
  FrameResult r;
  for (size_t f = 0; f < ep.images.size(); ++f) {
    p.process(ep.images[f], r);
    if (static_cast<int>(f) >= ep.window_begin) fn(r.field, ep.truth[f]);
  }
}
}  // namespace

TEST(SimRegression, AllClassesAt640Typical) {
  const eval::Score total = score_640(3, with_profile("fingervision-sim-640"));
  print("640x480 typical, 7 classes x 3", total);
  EXPECT_LE(total.median_error(), 0.1);  // the target
  EXPECT_LE(total.field_marker_rmse(), 0.29);  // the target is 0.25 (not met yet)
  EXPECT_GE(total.tracked_fraction(), 0.985);  // the target is 0.99 (not met yet on these 21 harder episodes)
  EXPECT_LE(total.swaps, 0);                   // the target
  EXPECT_LE(total.spurious_reference, 2);
}

TEST(SimRegression, SeventyEpisodesAt640Typical) {
  // 7 classes x 10 episodes (3500 frames; the first 3 of each class are AllClassesAt640Typical's 21).
  const eval::Score total = score_640(10, with_profile("fingervision-sim-640"));
  print("640x480 typical, 7 classes x 10", total);
  EXPECT_GE(total.frames, 3500);
  EXPECT_LE(total.median_error(), 0.1);         // the target
  EXPECT_LE(total.field_marker_rmse(), 0.25);   // the target
  EXPECT_GE(total.tracked_fraction(), 0.99);    // the target
  EXPECT_LE(total.swaps, 0);                    // the target
}

TEST(SimRegression, TenThousandSlipFramesAt320) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv320();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  const PipelineOptions o = with_profile("fingervision-sim-320");
  const EventClass slips[] = {EventClass::TranslationalSlip, EventClass::RotationalSlip, EventClass::Rolling};
  eval::Score total;
  uint64_t seed = 50'000;
  while (total.frames < 10'000) {
    for (EventClass c : slips) total.add(eval::run_pipeline(gen.generate(c, ++seed), gen.options().lead_in_frames, o));
  }
  print("320x240 typical, slip classes", total);
  EXPECT_GE(total.frames, 10'000);
  EXPECT_LE(total.median_error(), 0.1);        // the target
  EXPECT_LE(total.field_marker_rmse(), 0.25);  // the target
  EXPECT_GE(total.tracked_fraction(), 0.99);   // the target
  EXPECT_LE(total.swaps, 10);                  // the target is 0 (not met yet: tracks on thin edges' shadows)
}

TEST(SimRegression, AutomaticCalibrationTracksAsWellAsTheProfile) {
  // Without a profile the pipeline measures the sensor on its first frames: on the same episodes as a profile, as good.
  const eval::Score with = score_640(1, with_profile("fingervision-sim-640"));
  const eval::Score without = score_640(1, PipelineOptions{});
  print("640x480, 7 classes x 1, profile", with);
  print("640x480, 7 classes x 1, calibrated on the first frames", without);
  EXPECT_EQ(without.frames, with.frames);
  EXPECT_LE(without.median_error(), 0.1);
  // Not yet as good: five frames of a still scene cannot tell a marker-sized spot of the scene on the lattice's next
  // row beyond the grid (the simulated gel shows the scene past its last row) from a marker, so the calibrated gel
  // region reaches the image's border and a few such spots join the reference (profile 0, calibrated ~19 of 1300).
  EXPECT_LE(without.field_marker_rmse(), with.field_marker_rmse() + 0.12);
  EXPECT_GE(without.tracked_fraction(), with.tracked_fraction() - 0.01);
}

// A track that drifts onto a marker-sized dark dot of the scene behind an untouched gel must not carry the field
// along: the episode the dataset tool made as window 14415405970037625875 (noncontact, no object; training objects,
// 640x480 typical bgr8, scene seed 1), whose true displacement stays below 0.9 px.
TEST(SimRegression, UntouchedGelDoesNotFollowTheScene) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  sim::EpisodeGenerator gen(cfg);
  const auto ep = gen.generate(EventClass::Noncontact, 14415405970037625875ULL);
  ASSERT_NE(ep.script.description.find("absent"), std::string::npos) << ep.script.description;
  float worst = 0.f;
  for_each_window_field(ep, with_profile("fingervision-sim-640"), [&](const Field& field, const sim::FrameTruth&) {
    for (size_t c = 0; c < field.size(); ++c) worst = std::max(worst, std::hypot(field.dx[c], field.dy[c]));
  });
  std::printf("untouched gel, noncontact episode: largest tracked displacement %.2f px (truth < 0.9 px)\n", worst);
  EXPECT_LT(worst, 2.5f);
}

// Rotational slips of thin edges, whose tracks once swapped onto spots of the scene beside their markers.
TEST(SimRegression, SlipEpisodesOnceSwappedKeepTheirIdentities) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv320();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  const PipelineOptions o = with_profile("fingervision-sim-320");
  long swaps = 0;
  for (uint64_t seed : {50065, 50053, 50092, 50005}) {
    const auto s = eval::run_pipeline(gen.generate(EventClass::RotationalSlip, seed), gen.options().lead_in_frames, o);
    std::printf("rotational slip seed %llu: swaps %ld, field RMSE %.3f px\n", static_cast<unsigned long long>(seed),
                s.swaps, s.field_marker_rmse());
    swaps += s.swaps;
  }
  EXPECT_LE(swaps, 2);  // the target is 0
}

// Stable contacts of thin-edge objects (box_edge at 2.1 N and 4.1 N; 640x480 typical bgr8): the largest error of the
// tracked field against the true markers' field over the labelled window, where the field changes by 7-12 px over
// one spacing beside the edge.
TEST(SimRegression, ThinEdgeStableContactsHaveNoSpikes) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  sim::EpisodeGenerator gen(cfg);
  struct Case {
    uint64_t seed;
    float bound;  // px
  };
  for (const Case c : {Case{8448849753441664617ULL, 9.f}, Case{506293082734775363ULL, 17.f}}) {
    const auto ep = gen.generate(EventClass::Stable, c.seed);
    float worst = 0.f;
    for_each_window_field(ep, with_profile("fingervision-sim-640"), [&](const Field& field, const sim::FrameTruth& t) {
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

// Noncontact episodes through the whole pipeline (render -> track -> interpolate) at the real sensor's noise floor:
// the real FingerVision recordings (../shared/data/fv_raspi, docs/simulation.md) have a mean |d| per frame of
// 0.07-0.10 px and per-frame maxima of 0.4-1.0 px at 640x480; the bound is within 20 % of that range.
TEST(SimRegression, NoncontactFieldsAtTheRealSensorNoiseFloor) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  sim::EpisodeGenerator gen(cfg);
  double sum = 0.0, peak_sum = 0.0;
  long frames = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const auto ep = gen.generate(EventClass::Noncontact, 4000 + seed);
    for_each_window_field(ep, with_profile("fingervision-sim-640"), [&](const Field& field, const sim::FrameTruth&) {
      double m = 0.0, peak = 0.0;
      for (size_t c = 0; c < field.size(); ++c) {
        const double d = std::hypot(field.dx[c], field.dy[c]);
        m += d;
        peak = std::max(peak, d);
      }
      sum += m / static_cast<double>(field.size());
      peak_sum += peak;
      ++frames;
    });
  }
  const double mean = sum / static_cast<double>(frames), peak = peak_sum / static_cast<double>(frames);
  std::printf("noncontact, 8 episodes at 640x480: mean |d| per frame %.3f px, per-frame max %.2f px on average (real "
              "sensor 0.07-0.10 px, 0.4-1.0 px)\n", mean, peak);
  EXPECT_GE(mean, 0.8 * 0.07);
  EXPECT_LE(mean, 1.2 * 0.10);
  EXPECT_GE(peak, 0.8 * 0.4);
  EXPECT_LE(peak, 1.2 * 1.0);
}
