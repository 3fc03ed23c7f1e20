#pragma once
// Plain types of a parallel gripper (Robotiq 2F-85 style: opening 0..85 mm, speed, force limit), shared by the
// simulated gripper, the real drivers and the grasp orchestrator. Millimetres, newtons, seconds; the DDS
// adapters convert to the metres of tactile_msgs/GripperCommand and GripperState.
#include <cstdint>
#include <string>

namespace tactile::grasp {

/// GripperCommand.mode values.
enum class GripperMode : uint8_t { Position = 0, Stop = 1, Open = 2 };
/// GripperState.status values.
enum class GripperStatus : uint8_t { Idle = 0, Moving = 1, StoppedOnContact = 2, AtTarget = 3, Fault = 4 };
/// "idle", "moving", "stopped_on_contact", "at_target", "fault".
const char* status_name(GripperStatus s);

struct GripperCommand {
  GripperMode mode = GripperMode::Position;
  /// Target distance between the fingers, mm (Position mode).
  double opening_mm = 85.0;
  /// Finger speed limit, mm/s (> 0).
  double speed_mmps = 50.0;
  /// Grip force limit, N (> 0).
  double force_n = 20.0;
  std::string source;
  /// Throws InvalidInput naming the bad field (non-finite, negative opening, speed or force <= 0).
  void validate() const;
  bool operator==(const GripperCommand&) const = default;
};

struct GripperReading {
  double time_s = 0.0;
  GripperStatus status = GripperStatus::Idle;
  double opening_mm = 0.0;
  double velocity_mmps = 0.0;
  /// Measured (or simulated) grip force, N.
  double force_n = 0.0;
  double target_opening_mm = 0.0;
  /// Simulation only: height of the object above its start, mm; NaN from real hardware.
  double object_lift_mm = 0.0;
  std::string message;
};

/// Limits and compliance of a Robotiq 2F-85-like gripper with FingerVision pads.
struct GripperParams {
  std::string name = "robotiq_2f85_sim";
  double max_opening_mm = 85.0;
  double min_speed_mmps = 20.0;
  double max_speed_mmps = 150.0;
  double min_force_n = 20.0;
  double max_force_n = 235.0;
  /// Normal stiffness of one finger's gel pad, N/mm (the FingerVision gel is soft: a few N per mm).
  double pad_stiffness_n_per_mm = 8.0;
  /// |opening - target| below which the gripper reports AT_TARGET, mm.
  double position_tolerance_mm = 0.2;
  /// Throws InvalidInput naming the bad field.
  void validate() const;
};

}  // namespace tactile::grasp
