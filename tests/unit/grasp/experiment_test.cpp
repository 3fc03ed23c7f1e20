#include <gtest/gtest.h>

#include <cmath>

#include "tactile/grasp/experiment.hpp"

using namespace tactile;
using namespace tactile::grasp;

TEST(OpeningNoise, DeterministicWithTheRequestedSpread) {
  EXPECT_EQ(opening_noise(3, 1, 2, 1.0), opening_noise(3, 1, 2, 1.0));
  EXPECT_NE(opening_noise(3, 1, 2, 1.0), opening_noise(3, 1, 3, 1.0));
  double sum = 0, sq = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double x = opening_noise(7, i / 100, i % 100, 1.0);
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.06);
  EXPECT_NEAR(std::sqrt(sq / n), 1.0, 0.05);
  EXPECT_EQ(opening_noise(1, 0, 0, 0.0), 0.0);
}

TEST(GroundTruthSource, DelaysTruthAndPredictsSlipFromTheFrictionTrend) {
  TruthSourceParams p;
  p.latency_s = 0.2;
  GroundTruthEventSource src(p);
  std::vector<EventInput> ev;
  std::vector<ForecastInput> fc;
  sim::ContactState s;
  s.sensor = "left";
  s.object_name = "bottle";
  s.friction = 0.5f;
  s.in_contact = true;
  s.normal_force_n = 4.f;
  s.event_class = static_cast<uint8_t>(EventClass::Stable);
  int stable = 0;
  bool predicted = false;
  for (int i = 0; i <= 60; ++i) {  // 2 s at 30 Hz, shear rising to 0.98 mu N
    const double t = i / 30.0;
    s.shear_y_n = static_cast<float>(0.98 * 0.5 * 4.0 * i / 60.0);
    src.observe(s, t, ev, fc);
    if (t < 0.2) {
      EXPECT_TRUE(ev.empty()) << "no decision before the latency";
    }
  }
  for (const auto& e : ev) stable += e.cls == EventClass::Stable;
  EXPECT_EQ(stable, static_cast<int>(ev.size()));
  EXPECT_NEAR(static_cast<double>(ev.size()), 15 * 1.8, 2.0);
  for (const auto& f : fc) {
    ASSERT_EQ(f.classes.size(), 5u);
    predicted = predicted || f.classes.back() == EventClass::TranslationalSlip;
  }
  EXPECT_TRUE(predicted);
  EXPECT_NE(fc.front().classes.back(), EventClass::TranslationalSlip);  // low utilisation early
}

TEST(ContactExperiment, ClosedLoopBeatsOpenLoopAndIsDeterministic) {
  ExperimentParams p;
  GroundTruthEventSource src;
  std::vector<GraspObject> objs = {*find_grasp_object("box"), *find_grasp_object("ball")};
  auto a = run_contact_experiment(objs, 8, 1.0, p, src, 5);
  auto b = run_contact_experiment(objs, 8, 1.0, p, src, 5);
  int open = 0, closed = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].open_loop_success, b[i].open_loop_success);
    EXPECT_EQ(a[i].closed_loop_success, b[i].closed_loop_success);
    open += a[i].open_loop_success;
    closed += a[i].closed_loop_success;
  }
  EXPECT_EQ(closed, 16);
  EXPECT_LT(open, 14);
  EXPECT_GT(open, 0);
}

TEST(ContactExperiment, OpenLoopFailsWhenTheTargetIsWiderThanTheObject) {
  ExperimentParams p;
  GroundTruthEventSource src;
  const auto box = *find_grasp_object("box");
  EXPECT_FALSE(run_contact_trial(box, GraspMode::OpenLoop, +1.0, p, src, 1).success);
  EXPECT_TRUE(run_contact_trial(box, GraspMode::OpenLoop, -2.0, p, src, 1).success);
  auto closed = run_contact_trial(box, GraspMode::ClosedLoop, +1.0, p, src, 1);
  EXPECT_TRUE(closed.success) << closed.reason;
  EXPECT_NEAR(closed.final_lift_mm, p.controller.lift_height_mm, 2.0);
}

TEST(WeightsExperiment, SlipPredictionHoldsMoreWeights) {
  ExperimentParams p;
  p.keep_log = true;
  GroundTruthEventSource src;
  const auto bottle = *find_grasp_object("bottle");
  auto none = run_weights_trial(bottle, SlipReaction::None, p, src, 1);
  auto pred = run_weights_trial(bottle, SlipReaction::Predicted, p, src, 1);
  EXPECT_TRUE(none.dropped);
  EXPECT_EQ(none.tightenings, 0);
  EXPECT_GT(pred.weights_held, none.weights_held);
  EXPECT_GT(pred.tightenings, 0);
  EXPECT_FALSE(pred.log.empty());
  EXPECT_FALSE(pred.tighten_times_s.empty());
}
