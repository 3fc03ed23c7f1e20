#include <gtest/gtest.h>

#include "tactile/core/error.hpp"
#include "tactile/grasp/controller.hpp"

using namespace tactile;
using namespace tactile::grasp;

namespace {

GripperReading reading(double t, double opening, GripperStatus st = GripperStatus::Moving, double force = 0) {
  GripperReading r;
  r.time_s = t;
  r.opening_mm = opening;
  r.status = st;
  r.force_n = force;
  return r;
}

EventInput ev(EventClass c, double t, double conf = 0.9, std::string sensor = "left") {
  return {std::move(sensor), c, conf, t};
}

/// Drives a closed-loop controller to HOLDING; returns the last commanded opening.
void to_holding(GraspController& g) {
  g.start(0.0);
  g.on_gripper(reading(0.5, 85.0, GripperStatus::AtTarget));
  g.on_gripper(reading(1.0, 50.0));
  auto out = g.on_event(ev(EventClass::MakingContact, 1.05));
  ASSERT_TRUE(out.gripper);
  g.on_gripper(reading(1.3, 39.0, GripperStatus::StoppedOnContact, 30));
  auto lift = g.tick(1.3 + g.config().settle_s + 0.01);
  ASSERT_TRUE(lift.arm);
  g.tick(1.4 + g.config().settle_s + g.config().lift_time_s);
  ASSERT_EQ(g.phase(), Phase::Holding);
}

}  // namespace

TEST(GraspController, ClosedLoopClosesUntilMakingContactThenSqueezesAndLifts) {
  ControllerConfig cfg;
  cfg.squeeze_mm = 1.5;
  GraspController g(cfg);
  auto out = g.start(0.0);
  EXPECT_EQ(g.phase(), Phase::PreOpen);
  ASSERT_TRUE(out.gripper);
  EXPECT_EQ(out.gripper->opening_mm, 85.0);
  out = g.on_gripper(reading(0.5, 85.0, GripperStatus::AtTarget));
  EXPECT_EQ(g.phase(), Phase::Closing);
  ASSERT_TRUE(out.gripper);
  EXPECT_EQ(out.gripper->opening_mm, 0.0);
  EXPECT_EQ(out.gripper->speed_mmps, cfg.close_speed_mmps);
  EXPECT_EQ(out.gripper->force_n, cfg.close_force_n);
  g.on_gripper(reading(1.0, 40.0));
  // Other classes and weak decisions do not stop the closing.
  EXPECT_TRUE(g.on_event(ev(EventClass::Noncontact, 1.0)).empty());
  EXPECT_TRUE(g.on_event(ev(EventClass::MakingContact, 1.0, 0.3)).empty());
  EXPECT_EQ(g.phase(), Phase::Closing);
  out = g.on_event(ev(EventClass::MakingContact, 1.05));
  EXPECT_EQ(g.phase(), Phase::Squeezing);
  ASSERT_TRUE(out.gripper);
  EXPECT_DOUBLE_EQ(out.gripper->opening_mm, 40.0 - 1.5);
  EXPECT_EQ(out.gripper->force_n, cfg.hold_force_n);
  EXPECT_DOUBLE_EQ(g.status().contact_opening_mm, 40.0);
  EXPECT_FALSE(g.tick(1.1).arm);
  g.on_gripper(reading(1.3, 38.5, GripperStatus::AtTarget, 6));
  EXPECT_FALSE(g.tick(1.3 + cfg.settle_s - 0.05).arm);
  out = g.tick(1.3 + cfg.settle_s + 0.01);
  ASSERT_TRUE(out.arm);
  EXPECT_EQ(out.arm->height_mm, cfg.lift_height_mm);
  EXPECT_EQ(g.phase(), Phase::Lifting);
  g.tick(2.0 + cfg.settle_s + cfg.lift_time_s);
  EXPECT_EQ(g.phase(), Phase::Holding);
  g.tick(2.1 + cfg.settle_s + cfg.lift_time_s + cfg.hold_time_s);
  EXPECT_EQ(g.phase(), Phase::Done);
}

TEST(GraspController, NeedsTheConfiguredNumberOfSensors) {
  ControllerConfig cfg;
  cfg.contact_sensors_required = 2;
  GraspController g(cfg);
  g.start(0.0);
  g.on_gripper(reading(0.5, 85.0, GripperStatus::AtTarget));
  EXPECT_TRUE(g.on_event(ev(EventClass::MakingContact, 1.0, 0.9, "left")).empty());
  EXPECT_TRUE(g.on_event(ev(EventClass::MakingContact, 1.1, 0.9, "left")).empty());
  EXPECT_TRUE(g.on_event(ev(EventClass::MakingContact, 1.2, 0.9, "right")).gripper);
  EXPECT_EQ(g.phase(), Phase::Squeezing);
}

TEST(GraspController, ClosingWithoutContactFails) {
  GraspController g({});
  g.start(0.0);
  g.on_gripper(reading(0.5, 85.0, GripperStatus::AtTarget));
  g.on_gripper(reading(5.0, 0.0, GripperStatus::AtTarget));
  EXPECT_EQ(g.phase(), Phase::Failed);
  GraspController h({});
  h.start(0.0);
  h.on_gripper(reading(0.5, 85.0, GripperStatus::AtTarget));
  h.on_gripper(reading(1.0, 30.0, GripperStatus::StoppedOnContact, 20));
  h.tick(0.5 + h.config().close_timeout_s + 0.1);
  EXPECT_EQ(h.phase(), Phase::Failed);
}

TEST(GraspController, SlipTightensWithCooldownAndLimits) {
  ControllerConfig cfg;
  cfg.reaction = SlipReaction::Detected;
  cfg.max_force_n = 55;
  GraspController g(cfg);
  to_holding(g);
  const double t0 = 10.0;
  g.on_gripper(reading(t0, 38.0, GripperStatus::AtTarget, 10));
  const double target = g.status().target_opening_mm;
  auto out = g.on_event(ev(EventClass::TranslationalSlip, t0));
  ASSERT_TRUE(out.gripper);
  EXPECT_DOUBLE_EQ(out.gripper->opening_mm, std::min(target, 38.0) - cfg.tighten_step_mm);
  EXPECT_DOUBLE_EQ(out.gripper->force_n, cfg.hold_force_n + cfg.tighten_force_step_n);
  EXPECT_FALSE(g.on_event(ev(EventClass::RotationalSlip, t0 + 0.1)).gripper);  // cooldown
  out = g.on_event(ev(EventClass::Rolling, t0 + cfg.tighten_cooldown_s + 0.01));
  ASSERT_TRUE(out.gripper);
  EXPECT_DOUBLE_EQ(out.gripper->force_n, 55.0);  // capped at max_force_n
  EXPECT_EQ(g.status().tightenings, 2);
  EXPECT_FALSE(g.on_event(ev(EventClass::Stable, t0 + 2)).gripper);
  // Forecasts need SlipReaction::Predicted.
  ForecastInput f{"left", {EventClass::Stable, EventClass::TranslationalSlip}, {0.9, 0.9}, t0 + 3};
  EXPECT_FALSE(g.on_forecast(f).gripper);
}

TEST(GraspController, PredictedSlipTightensOnlyWithinTheConfiguredHorizons) {
  ControllerConfig cfg;
  cfg.reaction = SlipReaction::Predicted;
  cfg.forecast_horizons = 2;
  GraspController g(cfg);
  to_holding(g);
  ForecastInput far{"right", {EventClass::Stable, EventClass::Stable, EventClass::TranslationalSlip}, {1, 1, 1}, 10};
  EXPECT_FALSE(g.on_forecast(far).gripper);
  ForecastInput weak{"right", {EventClass::Stable, EventClass::TranslationalSlip}, {1, 0.2}, 10};
  EXPECT_FALSE(g.on_forecast(weak).gripper);
  ForecastInput near{"right", {EventClass::Stable, EventClass::RotationalSlip}, {1, 0.8}, 10};
  EXPECT_TRUE(g.on_forecast(near).gripper);
  EXPECT_EQ(g.status().slip_forecasts, 1);
}

// A tightening changes the field the predictor reads for its whole history; forecasts inside that time must not
// call for the next tightening, while detected slip still does.
TEST(GraspController, ForecastsRightAfterATighteningAreIgnored) {
  ControllerConfig cfg;
  cfg.reaction = SlipReaction::Predicted;
  GraspController g(cfg);
  to_holding(g);
  const ForecastInput slip{"left", {EventClass::TranslationalSlip}, {0.9}, 10.0};
  ASSERT_TRUE(g.on_forecast(slip).gripper);
  auto again = slip;
  again.time_s = 10.0 + cfg.tighten_cooldown_s + 0.05;  // past the cooldown, within the refractory period
  EXPECT_FALSE(g.on_forecast(again).gripper);
  EXPECT_EQ(g.status().refractory_forecasts, 1);
  EXPECT_EQ(g.status().slip_forecasts, 2);
  EXPECT_TRUE(g.on_event(ev(EventClass::RotationalSlip, again.time_s)).gripper);  // detected slip still reacts
  again.time_s += cfg.forecast_refractory_s + 0.01;
  EXPECT_TRUE(g.on_forecast(again).gripper);
  EXPECT_EQ(g.status().tightenings, 3);
  // Off with 0.
  cfg.forecast_refractory_s = 0;
  GraspController h(cfg);
  to_holding(h);
  ASSERT_TRUE(h.on_forecast(slip).gripper);
  again.time_s = 10.0 + cfg.tighten_cooldown_s + 0.05;
  EXPECT_TRUE(h.on_forecast(again).gripper);
  cfg.forecast_refractory_s = -1;
  EXPECT_THROW(GraspController{cfg}, InvalidInput);
}

TEST(GraspController, NoReactionIgnoresSlip) {
  ControllerConfig cfg;
  cfg.reaction = SlipReaction::None;
  GraspController g(cfg);
  to_holding(g);
  EXPECT_FALSE(g.on_event(ev(EventClass::TranslationalSlip, 10)).gripper);
  EXPECT_EQ(g.status().tightenings, 0);
}

TEST(GraspController, OpenLoopClosesToTheGivenOpeningThenLifts) {
  ControllerConfig cfg;
  cfg.mode = GraspMode::OpenLoop;
  GraspController g(cfg);
  EXPECT_THROW(g.start(0.0), InvalidInput);
  auto out = g.start(0.0, 31.2);
  ASSERT_TRUE(out.gripper);
  EXPECT_DOUBLE_EQ(out.gripper->opening_mm, 31.2);
  EXPECT_EQ(g.phase(), Phase::Closing);
  EXPECT_TRUE(g.on_event(ev(EventClass::MakingContact, 0.5)).empty());  // events do not matter
  g.on_gripper(reading(0.05, 85.0, GripperStatus::AtTarget));            // stale reading: ignored
  EXPECT_EQ(g.phase(), Phase::Closing);
  g.on_gripper(reading(1.2, 31.2, GripperStatus::AtTarget));
  EXPECT_EQ(g.phase(), Phase::Squeezing);
  EXPECT_TRUE(g.tick(1.2 + cfg.settle_s + 0.01).arm);
}

TEST(GraspController, ReleaseOpensAndLowers) {
  GraspController g({});
  to_holding(g);
  auto out = g.release(20.0);
  ASSERT_TRUE(out.gripper && out.arm);
  EXPECT_EQ(out.gripper->mode, GripperMode::Open);
  EXPECT_EQ(out.arm->height_mm, 0.0);
  g.on_gripper(reading(21.0, 85.0, GripperStatus::AtTarget));
  EXPECT_EQ(g.phase(), Phase::Idle);
}

TEST(GraspController, ConfigAndNamesAreChecked) {
  ControllerConfig cfg;
  cfg.close_speed_mmps = 0;
  EXPECT_THROW(GraspController{cfg}, InvalidInput);
  cfg = {};
  cfg.contact_events.clear();
  EXPECT_THROW(GraspController{cfg}, InvalidInput);
  EXPECT_EQ(parse_reaction("predicted"), SlipReaction::Predicted);
  EXPECT_EQ(parse_mode("open_loop"), GraspMode::OpenLoop);
  EXPECT_THROW(parse_mode("sideways"), InvalidInput);
  EXPECT_STREQ(phase_name(Phase::Squeezing), "squeezing");
}
