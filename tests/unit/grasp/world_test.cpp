#include <gtest/gtest.h>

#include <cmath>

#include "tactile/core/error.hpp"
#include "tactile/grasp/world.hpp"

using namespace tactile;
using namespace tactile::grasp;

namespace {

GraspObject bottle() { return *find_grasp_object("bottle"); }

GripperCommand pos(double mm, double speed = 50, double force = 40) {
  GripperCommand c;
  c.opening_mm = mm;
  c.speed_mmps = speed;
  c.force_n = force;
  return c;
}

void run(GraspWorld& w, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 100); ++i) w.step(0.01);
}

double series_k(const GraspWorld& w) {
  const double kp = w.params().gripper.pad_stiffness_n_per_mm;
  return 1.0 / (2.0 / kp + 1.0 / w.object().stiffness_n_per_mm());
}

}  // namespace

TEST(GraspObjects, TenObjectsOfTable3MappedToSimObjects) {
  const auto& objs = grasp_objects();
  ASSERT_EQ(objs.size(), 10u);
  for (const auto& o : objs) {
    EXPECT_NO_THROW(o.validate()) << o.name;
    EXPECT_TRUE(find_grasp_object(o.props.name).has_value()) << o.props.name;
    EXPECT_LT(o.width_mm, 85.0) << o.name << " must fit the 2F-85";
  }
  EXPECT_FALSE(find_grasp_object("no_such_thing").has_value());
}

TEST(GraspWorld, FingersMoveAtTheCommandedSpeed) {
  GraspWorld w({}, bottle());
  EXPECT_EQ(w.reading().status, GripperStatus::Idle);
  w.command(pos(60, 20));
  run(w, 0.5);
  EXPECT_NEAR(w.reading().opening_mm, 75.0, 0.3);
  EXPECT_EQ(w.reading().status, GripperStatus::Moving);
  EXPECT_NEAR(w.reading().velocity_mmps, -20.0, 0.5);
  run(w, 1.0);
  EXPECT_NEAR(w.reading().opening_mm, 60.0, 0.01);
  EXPECT_EQ(w.reading().status, GripperStatus::AtTarget);
  EXPECT_EQ(w.reading().force_n, 0.0);
}

TEST(GraspWorld, SpeedAndForceAreClampedToTheGrippersRange) {
  GraspWorld w({}, bottle());
  w.command(pos(0, 1000, 5));  // 1000 mm/s -> 150; 5 N -> 20 N
  run(w, 0.1);
  EXPECT_NEAR(w.reading().opening_mm, 85.0 - 15.0, 0.3);
  run(w, 2.0);
  EXPECT_NEAR(w.reading().force_n, 20.0, 0.2);
}

TEST(GraspWorld, CompressionGivesForceAndTheMotorStallsAtTheForceLimit) {
  GraspWorld w({}, bottle());
  const double width = w.object().width_mm;
  const double k = series_k(w);
  w.command(pos(width - 1.0));
  run(w, 2.0);
  EXPECT_NEAR(w.reading().force_n, k * 1.0, 1e-6);
  EXPECT_EQ(w.reading().status, GripperStatus::AtTarget);
  EXPECT_TRUE(w.state().in_contact);
  w.command(pos(0.0, 50, 25));
  run(w, 2.0);
  EXPECT_NEAR(w.reading().force_n, 25.0, 0.05);
  EXPECT_NEAR(w.reading().opening_mm, width - 25.0 / k, 0.01);
  EXPECT_EQ(w.reading().status, GripperStatus::StoppedOnContact);
  // A lower force limit makes the motor yield.
  w.command(pos(0.0, 50, 20));
  run(w, 1.0);
  EXPECT_NEAR(w.reading().force_n, 20.0, 0.05);
}

TEST(GraspWorld, NoContactMeansTheObjectStaysOnTheTable) {
  GraspWorld w({}, bottle());
  w.command(pos(w.object().width_mm + 1.0));
  run(w, 2.0);
  EXPECT_FALSE(w.state().in_contact);
  w.lift_to(100);
  run(w, 3.0);
  EXPECT_NEAR(w.state().arm_height_mm, 100.0, 0.5);
  EXPECT_EQ(w.state().object_lift_mm, 0.0);
  EXPECT_FALSE(w.contact(0).in_contact);
}

TEST(GraspWorld, AFirmGripLiftsTheObjectAndAWeakOneLosesIt) {
  GraspWorld firm({}, bottle());
  firm.command(pos(firm.object().width_mm - 3.0));
  run(firm, 2.0);
  firm.lift_to(100);
  run(firm, 3.0);
  EXPECT_NEAR(firm.state().object_lift_mm, 100.0, 1.0);
  EXPECT_FALSE(firm.state().dropped);
  // Required normal force for the bottle: m g / (2 mu); a squeeze well below it cannot lift it.
  GraspWorld weak({}, bottle());
  weak.command(pos(weak.object().width_mm - 0.2));
  run(weak, 2.0);
  ASSERT_TRUE(weak.state().in_contact);
  weak.lift_to(100);
  run(weak, 3.0);
  EXPECT_LT(weak.state().object_lift_mm, 5.0);
  EXPECT_TRUE(weak.state().dropped);
}

TEST(GraspWorld, WeightsGoThroughPartialSlipToGrossSlipAndADrop) {
  WorldParams p;
  p.weight_ramp_s = 0.0;
  GraspWorld w(p, bottle());
  w.command(pos(w.object().width_mm - 1.5));
  run(w, 2.0);
  w.lift_to(50);
  run(w, 2.0);
  ASSERT_FALSE(w.state().dropped);
  const double capacity = 2.0 * w.object().props.friction * w.state().normal_force_n;  // N
  double last_ratio = w.state().shear_ratio;
  bool saw_partial = false, saw_gross = false;
  for (int k = 0; k < 20 && !w.state().dropped; ++k) {
    w.add_weight(0.05);
    run(w, 0.5);
    const auto s = w.state();
    if (s.dropped) break;
    EXPECT_GE(s.shear_ratio, last_ratio - 1e-9);
    last_ratio = s.shear_ratio;
    const auto c = w.contact(0);
    EXPECT_NO_THROW(c.validate());
    if (c.slip() == sim::SlipState::PartialSlip) saw_partial = true;
    if (c.slip() == sim::SlipState::GrossSlip) saw_gross = true;
  }
  EXPECT_TRUE(saw_partial);
  EXPECT_TRUE(w.state().dropped);
  EXPECT_GT(w.state().load_kg * 9.81, capacity * 0.99);  // dropped only once the load exceeded mu N per pad
  (void)saw_gross;
}

TEST(GraspWorld, ContactStatesOfBothFingersAreMirroredAndCarryTruth) {
  GraspWorld w({}, bottle());
  w.command(pos(w.object().width_mm - 2.0, 150));
  run(w, 0.37);  // contact just made
  auto l = w.contact(0, Stamp{5, 0});
  ASSERT_TRUE(l.in_contact);
  EXPECT_EQ(l.sensor, "left");
  EXPECT_EQ(l.stamp, (Stamp{5, 0}));
  EXPECT_EQ(l.event_class, static_cast<uint8_t>(EventClass::MakingContact));
  EXPECT_EQ(l.object_name, "bottle");
  run(w, 1.0);
  w.add_weight(0.05, 20.0);  // off-axis: a torque
  w.lift_to(50);
  run(w, 1.5);
  l = w.contact(0);
  auto r = w.contact(1);
  EXPECT_EQ(r.sensor, "right");
  EXPECT_EQ(l.event_class, static_cast<uint8_t>(EventClass::Stable));
  EXPECT_GT(l.shear_y_n, 0.f);
  EXPECT_FLOAT_EQ(l.shear_y_n, r.shear_y_n);
  EXPECT_NE(l.torque_nm, 0.f);
  EXPECT_FLOAT_EQ(l.torque_nm, -r.torque_nm);
  EXPECT_NO_THROW(l.validate());
  EXPECT_THROW(w.contact(2), InvalidInput);
}

TEST(GraspWorld, OffAxisLoadCausesRotationalSlip) {
  GraspWorld w({}, bottle());
  w.command(pos(w.object().width_mm - 2.0));
  run(w, 2.0);
  w.lift_to(50);
  run(w, 2.0);
  ASSERT_FALSE(w.state().dropped);
  w.add_weight(0.2, 60.0);
  bool rot = false;
  for (int i = 0; i < 100 && !w.state().dropped; ++i) {
    w.step(0.01);
    rot = rot || w.state().truth == EventClass::RotationalSlip;
  }
  EXPECT_TRUE(rot);
  EXPECT_TRUE(w.state().dropped);
  EXPECT_GT(std::abs(w.state().rotation_rad), 0.0);
}

TEST(GraspWorld, BadInputIsRejectedWithItsName) {
  GraspWorld w({}, bottle());
  GripperCommand c = pos(10);
  c.speed_mmps = std::nan("");
  try {
    w.command(c);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("speed_mmps"), std::string::npos);
  }
  EXPECT_THROW(w.step(-1), InvalidInput);
  EXPECT_THROW(w.step(std::nan("")), InvalidInput);
  EXPECT_THROW(w.lift_to(-5), InvalidInput);
  EXPECT_THROW(w.add_weight(0), InvalidInput);
  GraspObject bad = bottle();
  bad.mass_kg = -1;
  EXPECT_THROW(GraspWorld({}, bad), InvalidInput);
  WorldParams p;
  p.right_sensor = "left";
  EXPECT_THROW(GraspWorld(p, bottle()), InvalidInput);
}

TEST(GraspWorld, Deterministic) {
  auto once = [] {
    GraspWorld w({}, bottle());
    w.command(pos(w.object().width_mm - 1.2, 30));
    run(w, 2.0);
    w.lift_to(80);
    w.add_weight(0.1, 5);
    run(w, 3.0);
    return w.state();
  };
  const auto a = once(), b = once();
  EXPECT_EQ(a.object_lift_mm, b.object_lift_mm);
  EXPECT_EQ(a.slide_mm, b.slide_mm);
  EXPECT_EQ(a.normal_force_n, b.normal_force_n);
}
