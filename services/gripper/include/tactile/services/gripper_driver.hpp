#pragma once
// The gripper driver interface of tactile-gripper, and its simulated implementation.
//
// A driver turns plain gripper commands (tactile::grasp::GripperCommand: opening mm, speed mm/s, force N)
// into motion and reports plain readings. The service calls it from one thread only:
//   command() when a gripper/command arrives, update(dt) once per period (the simulation advances, a real
//   driver polls its device), read() right after update() to publish gripper/state.
// To add a real gripper, implement this class (see docs/grasping.md, "Putting a real gripper in": a Robotiq
// 2F-85 over Modbus RTU is what the paper used) and construct it in main.cpp for --device.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tactile/core/time.hpp"
#include "tactile/grasp/world.hpp"
#include "tactile/sim/contact.hpp"

namespace tactile::services {

class GripperDriver {
 public:
  virtual ~GripperDriver() = default;
  /// Shown in GripperState.name ("robotiq_2f85_sim", "robotiq_2f85@/dev/ttyUSB0").
  virtual std::string name() const = 0;
  /// Starts executing a command (non-blocking). Throws InvalidInput for a command the device cannot take.
  virtual void command(const grasp::GripperCommand& c) = 0;
  /// Advances the driver by dt seconds of its clock (the simulation steps; a real driver polls).
  /// Throws IoError when the device stops answering.
  virtual void update(double dt) = 0;
  /// The latest reading (object_lift_mm NaN for real hardware).
  virtual grasp::GripperReading read() const = 0;

  /// Simulation only: the arm and the scenario. Real drivers return false (the arm is another process).
  virtual bool lift_to(double /*height_mm*/) { return false; }
  virtual bool add_weight(double /*kg*/, double /*offset_mm*/) { return false; }
  virtual bool reset_scenario(const std::string& /*object*/) { return false; }
  /// Simulation only: each finger's contact as the camera simulator needs it; empty for real hardware.
  virtual std::vector<sim::ContactState> contact_states(Stamp /*stamp*/) const { return {}; }
};

/// The simulated Robotiq 2F-85 with FingerVision pads holding an object (tactile::grasp::GraspWorld).
class SimGripperDriver : public GripperDriver {
 public:
  /// Throws InvalidInput for bad parameters or object.
  SimGripperDriver(grasp::WorldParams params, grasp::GraspObject object);
  std::string name() const override { return world_.params().gripper.name; }
  void command(const grasp::GripperCommand& c) override { world_.command(c); }
  void update(double dt) override { world_.step(dt); }
  grasp::GripperReading read() const override { return world_.reading(); }
  bool lift_to(double height_mm) override;
  bool add_weight(double kg, double offset_mm) override;
  /// Empty object: the same object again. Throws InvalidInput for an unknown object name.
  bool reset_scenario(const std::string& object) override;
  std::vector<sim::ContactState> contact_states(Stamp stamp) const override;
  const grasp::GraspWorld& world() const { return world_; }

 private:
  grasp::GraspWorld world_;
};

}  // namespace tactile::services
