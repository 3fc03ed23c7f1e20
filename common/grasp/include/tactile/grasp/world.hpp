#pragma once
// A physically grounded model of a parallel gripper holding an object, for the paper's grasping experiments
// (Sec. 4.3) without hardware:
//   - the fingers move toward the commanded opening at the commanded speed; between the fingers the object
//     (width w) and the two gel pads are compressed in series: normal force N = k (w - opening), with
//     1/k = 2/k_pad + 1/k_object (k_object from the object's hardness); the motor stalls when N reaches the
//     force limit (Robotiq behaviour: STOPPED_ON_CONTACT);
//   - the arm lifts (trapezoidal speed profile); once the table no longer carries the object, each finger
//     carries Q = m_total (g + a_arm) / 2 tangentially; weights added on top ramp into m_total;
//   - Coulomb friction with Cattaneo-Mindlin partial slip: stick while Q < mu N (the rim of the contact slips
//     first: PARTIAL_SLIP above half the limit), gross translational slip (kinetic friction) beyond it;
//     the object slides down between the pads and is dropped after max_slide_mm;
//   - torque from a centre of mass off the grasp axis: rotational gross slip beyond T_max = 3 pi mu N a / 16
//     (tactile::sim::max_torque_nm), dropped after max_rotation_rad.
// Each finger's contact is exported as a tactile::sim::ContactState (what the camera simulator renders),
// including the ground-truth contact event class.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/grasp/gripper.hpp"
#include "tactile/sim/contact.hpp"

namespace tactile::grasp {

/// An object of the grasping experiments: its contact properties come from tactile::sim's catalogue.
struct GraspObject {
  /// Name in the experiments (the paper's objects: box, ball, chess, ...).
  std::string name;
  /// Shape, size, hardness, friction (a tactile::sim catalogue object, so the camera can render it).
  sim::ObjectProps props;
  /// Width at the grasp site, mm.
  double width_mm = 40.0;
  double mass_kg = 0.1;
  /// Horizontal distance from the grasp axis to the centre of mass, mm (gives a torque about the pad normal).
  double com_offset_mm = 0.0;
  /// Normal stiffness of the object at the grasp site, N/mm (from hardness: 0.5 + 200 h^2).
  double stiffness_n_per_mm() const;
  /// Throws InvalidInput naming the bad field and the object.
  void validate() const;
};

/// The 10 objects of the contact-detection experiment (names after the paper's Table 3), each mapped to a
/// tactile::sim catalogue object.
const std::vector<GraspObject>& grasp_objects();
/// By experiment name ("box") or by sim catalogue name ("wood_block"); nullopt if unknown.
std::optional<GraspObject> find_grasp_object(std::string_view name);

struct WorldParams {
  GripperParams gripper;
  double gravity_mps2 = 9.81;
  /// Kinetic / static friction ratio.
  double kinetic_ratio = 0.85;
  /// Slide of the object along the pads (mm) and rotation (rad) after which it is lost.
  double max_slide_mm = 8.0;
  double max_rotation_rad = 0.6;
  /// Radius of gyration of the object about the pad normal, mm (rotational inertia m r^2).
  double gyration_radius_mm = 30.0;
  /// Arm: lift speed and acceleration.
  double lift_speed_mmps = 60.0;
  double lift_accel_mmps2 = 400.0;
  /// A weight put on the object loads it over this time, s.
  double weight_ramp_s = 0.3;
  /// Duration of the ground-truth making-contact / breaking-contact events after contact begins / ends, s.
  double making_contact_s = 0.4;
  double breaking_contact_s = 0.4;
  /// Slide speed (mm/s) and rotation speed (rad/s) above which the ground truth says slip.
  double slip_speed_mmps = 0.5;
  double slip_angular_radps = 0.03;
  /// Sensor names of the two fingers (left pad sees the object's +x as image +x, the right one mirrored).
  std::string left_sensor = "left";
  std::string right_sensor = "right";
  /// Internal integration step, s.
  double substep_s = 0.001;
  void validate() const;
};

/// Everything the simulation knows (for logs and plots; a real gripper knows only GripperReading).
struct WorldState {
  double time_s = 0.0;
  double opening_mm = 0.0;
  double target_opening_mm = 0.0;
  double force_limit_n = 0.0;
  double normal_force_n = 0.0;
  /// Tangential load and torque per finger.
  double tangential_n = 0.0;
  double torque_nm = 0.0;
  /// Friction utilisation: Q / (mu N) and T / T_max (>= 1: gross slip).
  double shear_ratio = 0.0;
  double torque_ratio = 0.0;
  double arm_height_mm = 0.0;
  double object_lift_mm = 0.0;
  double slide_mm = 0.0;
  double slide_speed_mmps = 0.0;
  double rotation_rad = 0.0;
  double angular_speed_radps = 0.0;
  double load_kg = 0.0;
  int weights = 0;
  bool in_contact = false;
  bool on_table = true;
  bool dropped = false;
  sim::SlipState slip = sim::SlipState::None;
  EventClass truth = EventClass::Noncontact;
};

class GraspWorld {
 public:
  /// Throws InvalidInput on bad parameters or object.
  GraspWorld(WorldParams params, GraspObject object);

  /// Object on the table between the open fingers, arm down, no weights, time 0.
  void reset(const GraspObject& object);
  void reset() { reset(object_); }
  /// A gripper command (clamped into the gripper's speed and force ranges, as the hardware does).
  /// Throws InvalidInput on an invalid command.
  void command(const GripperCommand& c);
  /// Arm: move to this height above the start, mm (0: back down).
  void lift_to(double height_mm);
  /// Puts a weight (kg) on the object, loading it over weight_ramp_s; offset_mm from the grasp axis.
  void add_weight(double kg, double offset_mm = 0.0);
  /// Advances by dt seconds (> 0).
  void step(double dt);

  double time() const { return t_; }
  GripperReading reading() const;
  /// Finger 0 (left) or 1 (right) as a ContactState stamped with stamp.
  sim::ContactState contact(int finger, Stamp stamp = {}) const;
  WorldState state() const;
  const GraspObject& object() const { return object_; }
  const WorldParams& params() const { return params_; }
  const GripperCommand& last_command() const { return cmd_; }

 private:
  void substep(double dt);
  double load_kg() const;
  double torque_load_nm() const;
  double normal_force() const;

  WorldParams params_;
  GraspObject object_;
  double k_ = 1.0;  // series stiffness of pad + object + pad, N/mm
  GripperCommand cmd_;
  bool commanded_ = false;
  double target_mm_ = 85.0;
  double force_limit_n_ = 20.0;
  double speed_mmps_ = 50.0;
  double t_ = 0.0;
  double opening_mm_ = 85.0;
  double velocity_mmps_ = 0.0;
  bool stalled_ = false;
  double arm_target_mm_ = 0.0, arm_mm_ = 0.0, arm_v_ = 0.0, arm_a_ = 0.0;
  double slide_mm_ = 0.0, slide_v_ = 0.0, slide_at_contact_ = 0.0;
  double phi_ = 0.0, omega_ = 0.0;
  double q_ = 0.0, torque_ = 0.0;
  bool dropped_ = false;
  bool in_contact_ = false;
  double contact_on_s_ = -1e9, contact_off_s_ = -1e9;
  struct Weight {
    double kg, offset_mm, t_added;
  };
  std::vector<Weight> weights_;
};

}  // namespace tactile::grasp
