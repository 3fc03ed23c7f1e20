// Tracking scored on simulated episodes with ground truth (tactile::sim). The acceptance targets
// are median marker position error <= 0.1 px, field RMSE <= 0.25 px, >= 99 % of visible markers tracked
// and zero identity swaps over 10,000 frames of slip sequences. NOT YET MET on the simulator's typical
// rendering (markers merged with dark clutter and behind strongly textured objects): these tests print the
// figures reached and guard them against regressions with the bounds below (see docs/tracking.md).
#include <gtest/gtest.h>

#include <cstdio>

#include "sim_eval.hpp"
#include "tactile/sim/episode.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
void print(const char* what, const eval::Score& s) {
  std::printf(
      "%s: frames %ld, median error %.3f px (p90 %.3f, p99 %.3f), field RMSE %.3f px vs true markers' field "
      "(%.3f vs the simulator's field, %.3f vs its noise-free field), "
      "tracked %.2f %% of visible, swaps %ld, spurious reference markers %ld, non-ok frames %ld\n",
      what, s.frames, s.median_error(), s.percentile_error(0.9), s.percentile_error(0.99), s.field_marker_rmse(),
      s.field_rmse(), s.field_clean_rmse(), 100.0 * s.tracked_fraction(), s.swaps, s.spurious_reference, s.bad_status);
}
}  // namespace

TEST(SimRegression, AllClassesAt640Typical) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv640();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  eval::Score total;
  for (int c = 0; c < kNumEventClasses; ++c) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const auto ep = gen.generate(static_cast<EventClass>(c), 1000 * static_cast<uint64_t>(c) + seed);
      const auto s = eval::run_pipeline(ep, gen.options().lead_in_frames);
      total.add(s);
    }
  }
  print("640x480 typical, 7 classes x 3", total);
  // Seen: median 0.19 px, field RMSE 1.6 px, 89 % tracked, 122 swapped marker-frames in 1050 frames.
  EXPECT_LE(total.median_error(), 0.25);
  EXPECT_LE(total.field_marker_rmse(), 2.0);
  EXPECT_GE(total.tracked_fraction(), 0.86);
  EXPECT_LE(total.swaps, 250);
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
  // Seen: median 0.12 px, field RMSE 0.56 px, 94 % tracked, 388 swapped marker-frames in 10,050 frames.
  EXPECT_GE(total.frames, 10'000);
  EXPECT_LE(total.swaps, 800);
  EXPECT_GE(total.tracked_fraction(), 0.92);
  EXPECT_LE(total.median_error(), 0.15);
  EXPECT_LE(total.field_marker_rmse(), 0.75);
}
