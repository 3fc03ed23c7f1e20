#include "tactile/grasp/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tactile/core/error.hpp"
#include "tactile/sim/objects.hpp"

namespace tactile::grasp {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput(what);
}
bool finite_pos(double v) { return std::isfinite(v) && v > 0.0; }
std::string num(double v) { return std::to_string(v); }

sim::ObjectProps sim_object(const char* name) {
  auto o = sim::find_object(name);
  if (!o) throw Error(std::string("grasp object catalogue: tactile::sim has no object '") + name + "'");
  return *o;
}

GraspObject make(const char* name, const char* sim_name, double width, double mass, double com) {
  GraspObject g;
  g.name = name;
  g.props = sim_object(sim_name);
  g.width_mm = width;
  g.mass_kg = mass;
  g.com_offset_mm = com;
  return g;
}

}  // namespace

const char* status_name(GripperStatus s) {
  switch (s) {
    case GripperStatus::Idle: return "idle";
    case GripperStatus::Moving: return "moving";
    case GripperStatus::StoppedOnContact: return "stopped_on_contact";
    case GripperStatus::AtTarget: return "at_target";
    case GripperStatus::Fault: return "fault";
  }
  return "unknown";
}

void GripperCommand::validate() const {
  require(static_cast<int>(mode) <= 2, "gripper command: mode " + std::to_string(static_cast<int>(mode)) +
                                           " is not POSITION(0), STOP(1) or OPEN(2)");
  require(std::isfinite(opening_mm) && opening_mm >= 0.0, "gripper command: opening_mm = " + num(opening_mm) + " must be >= 0");
  require(finite_pos(speed_mmps), "gripper command: speed_mmps = " + num(speed_mmps) + " must be > 0");
  require(finite_pos(force_n), "gripper command: force_n = " + num(force_n) + " must be > 0");
}

void GripperParams::validate() const {
  const std::string p = "gripper parameters '" + name + "': ";
  require(finite_pos(max_opening_mm), p + "max_opening_mm = " + num(max_opening_mm) + " must be > 0");
  require(finite_pos(min_speed_mmps) && std::isfinite(max_speed_mmps) && max_speed_mmps >= min_speed_mmps,
          p + "speed range " + num(min_speed_mmps) + ".." + num(max_speed_mmps) + " mm/s is not a positive range");
  require(finite_pos(min_force_n) && std::isfinite(max_force_n) && max_force_n >= min_force_n,
          p + "force range " + num(min_force_n) + ".." + num(max_force_n) + " N is not a positive range");
  require(finite_pos(pad_stiffness_n_per_mm), p + "pad_stiffness_n_per_mm = " + num(pad_stiffness_n_per_mm) + " must be > 0");
  require(finite_pos(position_tolerance_mm), p + "position_tolerance_mm = " + num(position_tolerance_mm) + " must be > 0");
}

double GraspObject::stiffness_n_per_mm() const { return 0.5 + 200.0 * props.hardness * props.hardness; }

void GraspObject::validate() const {
  const std::string p = "grasp object '" + name + "': ";
  props.validate();
  require(finite_pos(width_mm) && width_mm < 1000.0, p + "width_mm = " + num(width_mm) + " must be in (0, 1000)");
  require(finite_pos(mass_kg) && mass_kg < 100.0, p + "mass_kg = " + num(mass_kg) + " must be in (0, 100)");
  require(std::isfinite(com_offset_mm) && std::abs(com_offset_mm) < 1000.0,
          p + "com_offset_mm = " + num(com_offset_mm) + " must be finite and under 1000");
}

const std::vector<GraspObject>& grasp_objects() {
  // The paper's 10 objects (Table 3), each given the contact properties of the closest tactile::sim
  // catalogue object; widths are at the grasp site, masses and centre-of-mass offsets are estimates.
  static const std::vector<GraspObject> v = {
      make("box", "wood_block", 52.0, 0.20, 1.0),    make("ball", "plastic_ball", 40.0, 0.06, 0.0),
      make("chess", "rock", 26.0, 0.03, 0.5),        make("yellow", "sponge", 60.0, 0.02, 1.0),
      make("bottle", "bottle", 32.0, 0.30, 0.5),     make("cup", "soda_can", 54.0, 0.12, 1.0),
      make("cone", "toy_cone", 30.0, 0.04, 0.5),     make("rabbit", "plush_toy", 44.0, 0.05, 1.0),
      make("mouse", "eraser", 36.0, 0.09, 1.0),      make("power", "box_edge", 42.0, 0.22, 1.0),
  };
  return v;
}

std::optional<GraspObject> find_grasp_object(std::string_view name) {
  for (const auto& o : grasp_objects()) {
    if (o.name == name || o.props.name == name) return o;
  }
  if (auto s = sim::find_object(name)) {  // any sim object, with a plausible width and mass
    GraspObject g;
    g.name = s->name;
    g.props = *s;
    g.width_mm = std::clamp(2.0 * s->size_mm, 5.0, 80.0);
    g.mass_kg = 0.1;
    return g;
  }
  return std::nullopt;
}

void WorldParams::validate() const {
  gripper.validate();
  const std::string p = "world parameters: ";
  require(finite_pos(gravity_mps2), p + "gravity_mps2 = " + num(gravity_mps2) + " must be > 0");
  require(finite_pos(kinetic_ratio) && kinetic_ratio <= 1.0, p + "kinetic_ratio = " + num(kinetic_ratio) + " must be in (0, 1]");
  require(finite_pos(max_slide_mm), p + "max_slide_mm = " + num(max_slide_mm) + " must be > 0");
  require(finite_pos(max_rotation_rad), p + "max_rotation_rad = " + num(max_rotation_rad) + " must be > 0");
  require(finite_pos(gyration_radius_mm), p + "gyration_radius_mm = " + num(gyration_radius_mm) + " must be > 0");
  require(finite_pos(lift_speed_mmps), p + "lift_speed_mmps = " + num(lift_speed_mmps) + " must be > 0");
  require(finite_pos(lift_accel_mmps2), p + "lift_accel_mmps2 = " + num(lift_accel_mmps2) + " must be > 0");
  require(std::isfinite(weight_ramp_s) && weight_ramp_s >= 0.0, p + "weight_ramp_s = " + num(weight_ramp_s) + " must be >= 0");
  require(std::isfinite(making_contact_s) && making_contact_s >= 0.0, p + "making_contact_s must be >= 0");
  require(std::isfinite(breaking_contact_s) && breaking_contact_s >= 0.0, p + "breaking_contact_s must be >= 0");
  require(finite_pos(slip_speed_mmps), p + "slip_speed_mmps = " + num(slip_speed_mmps) + " must be > 0");
  require(finite_pos(slip_angular_radps), p + "slip_angular_radps = " + num(slip_angular_radps) + " must be > 0");
  require(!left_sensor.empty() && !right_sensor.empty() && left_sensor != right_sensor,
          p + "sensor names '" + left_sensor + "', '" + right_sensor + "' must be two different non-empty names");
  require(finite_pos(substep_s) && substep_s <= 0.01, p + "substep_s = " + num(substep_s) + " must be in (0, 0.01]");
}

GraspWorld::GraspWorld(WorldParams params, GraspObject object) : params_(std::move(params)) {
  params_.validate();
  reset(object);
}

void GraspWorld::reset(const GraspObject& object) {
  object.validate();
  object_ = object;
  const double kp = params_.gripper.pad_stiffness_n_per_mm;
  k_ = 1.0 / (2.0 / kp + 1.0 / object_.stiffness_n_per_mm());
  cmd_ = GripperCommand{};
  commanded_ = false;
  target_mm_ = opening_mm_ = params_.gripper.max_opening_mm;
  force_limit_n_ = params_.gripper.min_force_n;
  speed_mmps_ = params_.gripper.min_speed_mmps;
  t_ = velocity_mmps_ = 0.0;
  stalled_ = false;
  arm_target_mm_ = arm_mm_ = arm_v_ = arm_a_ = 0.0;
  slide_mm_ = slide_v_ = slide_at_contact_ = phi_ = omega_ = q_ = torque_ = 0.0;
  dropped_ = in_contact_ = false;
  contact_on_s_ = contact_off_s_ = -1e9;
  weights_.clear();
}

void GraspWorld::command(const GripperCommand& c) {
  c.validate();
  const auto& g = params_.gripper;
  cmd_ = c;
  commanded_ = true;
  speed_mmps_ = std::clamp(c.speed_mmps, g.min_speed_mmps, g.max_speed_mmps);
  force_limit_n_ = std::clamp(c.force_n, g.min_force_n, g.max_force_n);
  switch (c.mode) {
    case GripperMode::Position: target_mm_ = std::clamp(c.opening_mm, 0.0, g.max_opening_mm); break;
    case GripperMode::Stop: target_mm_ = opening_mm_; break;
    case GripperMode::Open: target_mm_ = g.max_opening_mm; break;
  }
}

void GraspWorld::lift_to(double height_mm) {
  require(std::isfinite(height_mm) && height_mm >= 0.0 && height_mm < 2000.0,
          "arm: lift height " + num(height_mm) + " mm must be in 0..2000");
  arm_target_mm_ = height_mm;
}

void GraspWorld::add_weight(double kg, double offset_mm) {
  require(finite_pos(kg) && kg < 100.0, "scenario: weight of " + num(kg) + " kg must be in (0, 100)");
  require(std::isfinite(offset_mm) && std::abs(offset_mm) < 1000.0, "scenario: weight offset " + num(offset_mm) + " mm");
  weights_.push_back({kg, offset_mm, t_});
}

double GraspWorld::load_kg() const {
  double m = object_.mass_kg;
  for (const auto& w : weights_) {
    const double f = params_.weight_ramp_s > 0 ? std::clamp((t_ - w.t_added) / params_.weight_ramp_s, 0.0, 1.0) : 1.0;
    m += w.kg * f;
  }
  return m;
}

double GraspWorld::torque_load_nm() const {
  double t = object_.mass_kg * object_.com_offset_mm;
  for (const auto& w : weights_) {
    const double f = params_.weight_ramp_s > 0 ? std::clamp((t_ - w.t_added) / params_.weight_ramp_s, 0.0, 1.0) : 1.0;
    t += w.kg * f * w.offset_mm;
  }
  return t * 1e-3 * params_.gravity_mps2;
}

double GraspWorld::normal_force() const {
  if (dropped_ || opening_mm_ >= object_.width_mm) return 0.0;
  return k_ * (object_.width_mm - opening_mm_);
}

void GraspWorld::step(double dt) {
  require(std::isfinite(dt) && dt > 0.0 && dt < 10.0, "world step: dt = " + num(dt) + " s must be in (0, 10)");
  const int n = std::max(1, static_cast<int>(std::ceil(dt / params_.substep_s - 1e-9)));
  for (int i = 0; i < n; ++i) substep(dt / n);
}

void GraspWorld::substep(double dt) {
  const auto& g = params_.gripper;
  const double w = object_.width_mm;
  // Fingers: rate-limited toward the target; the motor stalls where the force reaches its limit and yields
  // (opens) when the limit is lowered below the present force.
  const double prev = opening_mm_;
  const double max_step = speed_mmps_ * dt;
  double o = prev + std::clamp(target_mm_ - prev, -max_step, max_step);
  stalled_ = false;
  if (!dropped_ && o < w) {
    const double o_stall = w - force_limit_n_ / k_;
    if (o < o_stall) {
      o = prev < o_stall ? std::min(o_stall, prev + max_step) : o_stall;
      stalled_ = target_mm_ < o - g.position_tolerance_mm;
    }
  }
  opening_mm_ = std::clamp(o, 0.0, g.max_opening_mm);
  velocity_mmps_ = (opening_mm_ - prev) / dt;

  // Arm: trapezoidal profile toward its target height.
  const double e = arm_target_mm_ - arm_mm_;
  const double v_des = std::copysign(std::min(params_.lift_speed_mmps, std::sqrt(2.0 * params_.lift_accel_mmps2 * std::abs(e))), e);
  arm_a_ = std::clamp((v_des - arm_v_) / dt, -params_.lift_accel_mmps2, params_.lift_accel_mmps2);
  arm_v_ += arm_a_ * dt;
  arm_mm_ += arm_v_ * dt;

  t_ += dt;
  const double nf = normal_force();
  const bool contact = nf > 1e-3;
  if (contact != in_contact_) {
    (contact ? contact_on_s_ : contact_off_s_) = t_;
    if (contact) slide_at_contact_ = slide_mm_;
  }
  in_contact_ = contact;

  // Object along the pads (slide_v_ > 0: the object moves down relative to the fingers).
  const double m = load_kg();
  const double gmm = params_.gravity_mps2 * 1000.0;  // mm/s^2
  const double mu = object_.props.friction;
  const double cap = 2.0 * mu * nf;                                          // static friction, both pads, N
  const double kin = params_.kinetic_ratio * cap;                            // kinetic
  const double z_obj = arm_mm_ - slide_mm_;
  if (dropped_) {
    q_ = torque_ = slide_v_ = omega_ = 0.0;
    return;
  }
  if (!contact) {
    q_ = torque_ = slide_v_ = omega_ = 0.0;
    if (z_obj > 0.5) dropped_ = true;     // nothing holds it any more: it falls
    else slide_mm_ = arm_mm_;             // resting on the table while the empty fingers move
    return;
  }
  const double f_req = m * (gmm + arm_a_) * 1e-3;  // N the pads must carry to move the object with the arm
  const bool resting = z_obj <= 0.0;
  if (slide_v_ <= 0.0 && f_req <= cap) {
    slide_v_ = 0.0;
    // The table carries the object until the arm pulls it up.
    q_ = (resting && arm_v_ <= 0.0) ? 0.0 : 0.5 * f_req;
    if (resting && arm_v_ < 0.0) slide_mm_ = arm_mm_;
  } else {
    // Gross slip: kinetic friction decelerates the object relative to the arm.
    const double a_obj = (kin - m * gmm * 1e-3) / m * 1e3;  // absolute acceleration of the object, mm/s^2
    if (resting && a_obj <= 0.0) {
      slide_v_ = arm_v_;  // object stays on the table, the pads rub along it
    } else {
      slide_v_ += (arm_a_ - a_obj) * dt;
    }
    if (slide_v_ <= 0.0) slide_v_ = 0.0;
    q_ = 0.5 * kin;
    slide_mm_ += slide_v_ * dt;
    if (slide_mm_ - slide_at_contact_ > params_.max_slide_mm) dropped_ = true;
  }

  // Rotation about the pad normal from the centre of mass off the grasp axis (and off-axis weights).
  const double t_req = resting ? 0.0 : torque_load_nm();
  const double t_cap = 2.0 * sim::max_torque_nm(object_.props, nf);
  const double inertia = m * std::pow(params_.gyration_radius_mm * 1e-3, 2);  // kg m^2
  if (omega_ == 0.0 && std::abs(t_req) <= t_cap) {
    torque_ = 0.5 * t_req;
  } else {
    const double dir = omega_ != 0.0 ? std::copysign(1.0, omega_) : std::copysign(1.0, t_req);
    const double fr = params_.kinetic_ratio * t_cap;
    const double w_new = omega_ + (t_req - dir * fr) / inertia * dt;
    omega_ = (w_new * dir <= 0.0) ? 0.0 : w_new;  // friction stops the rotation, never reverses it
    torque_ = 0.5 * dir * fr;
    phi_ += omega_ * dt;
    if (std::abs(phi_) > params_.max_rotation_rad) dropped_ = true;
  }
  if (dropped_) {
    q_ = torque_ = slide_v_ = omega_ = 0.0;
  }
}

GripperReading GraspWorld::reading() const {
  GripperReading r;
  r.time_s = t_;
  r.opening_mm = opening_mm_;
  r.velocity_mmps = velocity_mmps_;
  r.force_n = normal_force();
  r.target_opening_mm = target_mm_;
  r.object_lift_mm = state().object_lift_mm;
  if (!commanded_) r.status = GripperStatus::Idle;
  else if (stalled_) r.status = GripperStatus::StoppedOnContact;
  else if (std::abs(opening_mm_ - target_mm_) <= params_.gripper.position_tolerance_mm) r.status = GripperStatus::AtTarget;
  else if (std::abs(velocity_mmps_) > 1e-6) r.status = GripperStatus::Moving;
  else r.status = GripperStatus::StoppedOnContact;  // blocked without reaching the target
  r.message = dropped_ ? "object dropped" : (in_contact_ ? "holding" : "");
  return r;
}

WorldState GraspWorld::state() const {
  WorldState s;
  s.time_s = t_;
  s.opening_mm = opening_mm_;
  s.target_opening_mm = target_mm_;
  s.force_limit_n = force_limit_n_;
  s.normal_force_n = normal_force();
  s.tangential_n = q_;
  s.torque_nm = torque_;
  const double mu = object_.props.friction;
  s.shear_ratio = s.normal_force_n > 0 ? q_ / (mu * s.normal_force_n) : 0.0;
  const double tmax = s.normal_force_n > 0 ? sim::max_torque_nm(object_.props, s.normal_force_n) : 0.0;
  s.torque_ratio = tmax > 0 ? std::abs(torque_) / tmax : 0.0;
  s.arm_height_mm = arm_mm_;
  s.object_lift_mm = dropped_ ? 0.0 : std::max(0.0, arm_mm_ - slide_mm_);
  s.slide_mm = slide_mm_ - slide_at_contact_;
  s.slide_speed_mmps = slide_v_;
  s.rotation_rad = phi_;
  s.angular_speed_radps = omega_;
  s.load_kg = load_kg();
  s.weights = static_cast<int>(weights_.size());
  s.in_contact = in_contact_;
  s.on_table = s.object_lift_mm <= 0.0;
  s.dropped = dropped_;
  const bool sliding = slide_v_ > params_.slip_speed_mmps;
  const bool turning = std::abs(omega_) > params_.slip_angular_radps;
  if (!in_contact_) s.slip = sim::SlipState::None;
  else if (slide_v_ > 0.0 || omega_ != 0.0) s.slip = sim::SlipState::GrossSlip;
  else if (std::max(s.shear_ratio, s.torque_ratio) >= 0.5) s.slip = sim::SlipState::PartialSlip;
  else s.slip = sim::SlipState::Stick;
  if (in_contact_) {
    if (t_ - contact_on_s_ < params_.making_contact_s) s.truth = EventClass::MakingContact;
    else if (sliding) s.truth = EventClass::TranslationalSlip;
    else if (turning) s.truth = EventClass::RotationalSlip;
    else s.truth = EventClass::Stable;
  } else {
    s.truth = (t_ - contact_off_s_ < params_.breaking_contact_s) ? EventClass::BreakingContact : EventClass::Noncontact;
  }
  return s;
}

sim::ContactState GraspWorld::contact(int finger, Stamp stamp) const {
  require(finger == 0 || finger == 1, "world: finger " + std::to_string(finger) + " is not 0 (left) or 1 (right)");
  const WorldState s = state();
  const double mirror = finger == 0 ? 1.0 : -1.0;
  sim::ContactState c;
  c.stamp = stamp;
  c.sensor = finger == 0 ? params_.left_sensor : params_.right_sensor;
  c.in_contact = s.in_contact;
  c.object_name = object_.props.name;
  c.object_shape = static_cast<uint8_t>(object_.props.shape);
  c.object_hardness = static_cast<float>(object_.props.hardness);
  c.friction = static_cast<float>(object_.props.friction);
  c.event_class = static_cast<uint8_t>(s.truth);
  c.slip_state = static_cast<uint8_t>(s.slip);
  if (!s.in_contact) return c;
  // Gravity points along image +y on both pads; the right pad sees the scene mirrored in x.
  c.center_x_mm = 0.f;
  c.center_y_mm = static_cast<float>(std::clamp(s.slide_mm, -10.0, 10.0));
  c.radius_mm = 0.f;  // the camera simulator computes it from the object (Hertz)
  c.normal_force_n = static_cast<float>(s.normal_force_n);
  c.shear_x_n = 0.f;
  c.shear_y_n = static_cast<float>(s.tangential_n);
  c.torque_nm = static_cast<float>(mirror * s.torque_nm);
  c.slip_velocity_y_mmps = static_cast<float>(s.slide_speed_mmps);
  c.slip_angular_velocity_radps = static_cast<float>(mirror * s.angular_speed_radps);
  return c;
}

}  // namespace tactile::grasp
