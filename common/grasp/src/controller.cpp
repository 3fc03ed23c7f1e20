#include "tactile/grasp/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "tactile/core/error.hpp"

namespace tactile::grasp {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("grasp controller config: " + what);
}
bool pos(double v) { return std::isfinite(v) && v > 0.0; }
bool nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
std::string num(double v) {  // shortest form ("85", "31.25"), not std::to_string's "85.000000"
  std::ostringstream o;
  o << v;
  return o.str();
}
// A reading this soon after a command may still describe the previous motion.
constexpr double kCommandLatencyS = 0.1;

}  // namespace

const char* mode_name(GraspMode m) { return m == GraspMode::ClosedLoop ? "closed_loop" : "open_loop"; }
const char* reaction_name(SlipReaction r) {
  switch (r) {
    case SlipReaction::None: return "none";
    case SlipReaction::Detected: return "detected";
    case SlipReaction::Predicted: return "predicted";
  }
  return "unknown";
}
const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Idle: return "idle";
    case Phase::PreOpen: return "pre_open";
    case Phase::Closing: return "closing";
    case Phase::Squeezing: return "squeezing";
    case Phase::Lifting: return "lifting";
    case Phase::Holding: return "holding";
    case Phase::Releasing: return "releasing";
    case Phase::Done: return "done";
    case Phase::Failed: return "failed";
  }
  return "unknown";
}
GraspMode parse_mode(std::string_view s) {
  if (s == "closed_loop" || s == "closed" || s == "closed-loop") return GraspMode::ClosedLoop;
  if (s == "open_loop" || s == "open" || s == "open-loop") return GraspMode::OpenLoop;
  throw InvalidInput("grasp mode '" + std::string(s) + "' is not closed_loop or open_loop");
}
SlipReaction parse_reaction(std::string_view s) {
  if (s == "none") return SlipReaction::None;
  if (s == "detected" || s == "detect") return SlipReaction::Detected;
  if (s == "predicted" || s == "predict") return SlipReaction::Predicted;
  throw InvalidInput("slip reaction '" + std::string(s) + "' is not none, detected or predicted");
}

void ControllerConfig::validate() const {
  require(nonneg(pre_grasp_opening_mm), "pre_grasp_opening_mm = " + num(pre_grasp_opening_mm) + " must be >= 0");
  require(pos(open_speed_mmps), "open_speed_mmps = " + num(open_speed_mmps) + " must be > 0");
  require(pos(close_speed_mmps), "close_speed_mmps = " + num(close_speed_mmps) + " must be > 0");
  require(pos(close_force_n), "close_force_n = " + num(close_force_n) + " must be > 0");
  require(nonneg(min_opening_mm) && min_opening_mm < pre_grasp_opening_mm,
          "min_opening_mm = " + num(min_opening_mm) + " must be in [0, pre_grasp_opening_mm)");
  require(pos(close_timeout_s), "close_timeout_s = " + num(close_timeout_s) + " must be > 0");
  require(!contact_events.empty(), "contact_events is empty");
  require(std::isfinite(min_confidence) && min_confidence >= 0.0 && min_confidence <= 1.0,
          "min_confidence = " + num(min_confidence) + " must be in 0..1");
  require(contact_sensors_required >= 1, "contact_sensors_required = " + std::to_string(contact_sensors_required) + " must be >= 1");
  require(nonneg(squeeze_mm), "squeeze_mm = " + num(squeeze_mm) + " must be >= 0");
  require(pos(hold_force_n), "hold_force_n = " + num(hold_force_n) + " must be > 0");
  require(pos(open_loop_speed_mmps), "open_loop_speed_mmps = " + num(open_loop_speed_mmps) + " must be > 0");
  require(nonneg(settle_s), "settle_s = " + num(settle_s) + " must be >= 0");
  require(nonneg(lift_height_mm), "lift_height_mm = " + num(lift_height_mm) + " must be >= 0");
  require(nonneg(lift_time_s), "lift_time_s = " + num(lift_time_s) + " must be >= 0");
  require(std::isfinite(hold_time_s), "hold_time_s must be finite");
  require(nonneg(tighten_step_mm), "tighten_step_mm = " + num(tighten_step_mm) + " must be >= 0");
  require(nonneg(tighten_force_step_n), "tighten_force_step_n = " + num(tighten_force_step_n) + " must be >= 0");
  require(pos(max_force_n), "max_force_n = " + num(max_force_n) + " must be > 0");
  require(nonneg(tighten_cooldown_s), "tighten_cooldown_s = " + num(tighten_cooldown_s) + " must be >= 0");
  require(nonneg(forecast_refractory_s), "forecast_refractory_s = " + num(forecast_refractory_s) + " must be >= 0");
  require(max_tightenings >= 0, "max_tightenings = " + std::to_string(max_tightenings) + " must be >= 0");
  require(forecast_horizons >= 1, "forecast_horizons = " + std::to_string(forecast_horizons) + " must be >= 1");
}

GraspController::GraspController(ControllerConfig config) : config_(std::move(config)) {
  config_.validate();
  reset();
}

void GraspController::reset() {
  status_ = ControllerStatus{};
  status_.mode = config_.mode;
  status_.reaction = config_.reaction;
  status_.contact_time_s = std::numeric_limits<double>::quiet_NaN();
  status_.contact_opening_mm = std::numeric_limits<double>::quiet_NaN();
  contact_sensors_.clear();
  last_tighten_s_ = -1e9;
  target_reached_ = false;
  pre_grasp_mm_ = config_.pre_grasp_opening_mm;
}

void GraspController::enter(Phase p, double now_s, std::string reason) {
  status_.phase = p;
  status_.phase_since_s = now_s;
  status_.reason = std::move(reason);
  target_reached_ = false;
}

GripperCommand GraspController::position(double opening_mm, double speed, double force) const {
  GripperCommand c;
  c.mode = GripperMode::Position;
  c.opening_mm = std::max(0.0, opening_mm);
  c.speed_mmps = speed;
  c.force_n = force;
  c.source = "orchestrator";
  return c;
}

ControllerOutput GraspController::start(double now_s, std::optional<double> opening_mm) {
  reset();
  ControllerOutput out;
  if (config_.mode == GraspMode::ClosedLoop) {
    if (opening_mm && !(std::isfinite(*opening_mm) && *opening_mm > config_.min_opening_mm)) {
      throw InvalidInput("grasp controller: pre-grasp opening " + num(*opening_mm) + " mm must be above min_opening_mm");
    }
    pre_grasp_mm_ = opening_mm.value_or(config_.pre_grasp_opening_mm);
    enter(Phase::PreOpen, now_s, "grasp started (closed loop from " + num(pre_grasp_mm_) + " mm)");
    out.gripper = position(pre_grasp_mm_, config_.open_speed_mmps, config_.close_force_n);
  } else {
    if (!opening_mm || !std::isfinite(*opening_mm) || *opening_mm < 0.0) {
      throw InvalidInput("grasp controller: an open-loop grasp needs a target opening >= 0 mm, got " +
                         (opening_mm ? num(*opening_mm) : std::string("none")));
    }
    enter(Phase::Closing, now_s, "grasp started (open loop to " + num(*opening_mm) + " mm)");
    closing_since_s_ = now_s;
    out.gripper = position(*opening_mm, config_.open_loop_speed_mmps, config_.hold_force_n);
  }
  status_.target_opening_mm = out.gripper->opening_mm;
  status_.force_limit_n = out.gripper->force_n;
  return out;
}

ControllerOutput GraspController::release(double now_s) {
  enter(Phase::Releasing, now_s, "release requested");
  ControllerOutput out;
  GripperCommand c;
  c.mode = GripperMode::Open;
  c.opening_mm = config_.pre_grasp_opening_mm;
  c.speed_mmps = config_.open_speed_mmps;
  c.force_n = config_.close_force_n;
  c.source = "orchestrator";
  out.gripper = c;
  out.arm = ArmCommand{0.0};
  status_.target_opening_mm = c.opening_mm;
  return out;
}

bool GraspController::holding() const {
  return status_.phase == Phase::Lifting || status_.phase == Phase::Holding || status_.phase == Phase::Done;
}

ControllerOutput GraspController::on_gripper(const GripperReading& r) {
  last_reading_ = r;
  ControllerOutput out;
  const double t = r.time_s;
  const bool fresh = t >= status_.phase_since_s + kCommandLatencyS;
  switch (status_.phase) {
    case Phase::PreOpen:
      if (std::abs(r.opening_mm - pre_grasp_mm_) <= 1.0 ||
          (fresh && r.status == GripperStatus::AtTarget)) {
        enter(Phase::Closing, t, "pre-grasp opening reached");
        closing_since_s_ = t;
        out.gripper = position(config_.min_opening_mm, config_.close_speed_mmps, config_.close_force_n);
        status_.target_opening_mm = out.gripper->opening_mm;
        status_.force_limit_n = out.gripper->force_n;
      }
      break;
    case Phase::Closing:
      if (!fresh) break;
      if (config_.mode == GraspMode::OpenLoop) {
        if (r.status == GripperStatus::AtTarget || r.status == GripperStatus::StoppedOnContact) {
          enter(Phase::Squeezing, t, std::string("open-loop target reached (") + status_name(r.status) + ")");
          target_reached_ = true;
        }
      } else if (r.opening_mm <= config_.min_opening_mm + 0.5 && r.status == GripperStatus::AtTarget) {
        enter(Phase::Failed, t, "closed to " + num(r.opening_mm) + " mm without a contact event");
      }
      break;
    case Phase::Squeezing:
      if (fresh && !target_reached_ &&
          (r.status == GripperStatus::AtTarget || r.status == GripperStatus::StoppedOnContact)) {
        target_reached_ = true;
        status_.phase_since_s = t;  // settle from here
      }
      break;
    case Phase::Releasing:
      if (fresh && r.opening_mm >= config_.pre_grasp_opening_mm - 1.0) enter(Phase::Idle, t, "released");
      break;
    default: break;
  }
  auto more = tick(t);
  if (more.gripper) out.gripper = more.gripper;
  if (more.arm) out.arm = more.arm;
  return out;
}

ControllerOutput GraspController::on_event(const EventInput& e) {
  ControllerOutput out;
  if (!std::isfinite(e.confidence) || e.confidence < config_.min_confidence) return out;
  if (status_.phase == Phase::Closing && config_.mode == GraspMode::ClosedLoop &&
      config_.contact_events.count(e.cls) > 0 && e.time_s >= closing_since_s_) {
    contact_sensors_.insert(e.sensor);
    if (static_cast<int>(contact_sensors_.size()) >= config_.contact_sensors_required) {
      const double opening = last_reading_ ? last_reading_->opening_mm : status_.target_opening_mm;
      status_.contact_time_s = e.time_s;
      status_.contact_opening_mm = opening;
      enter(Phase::Squeezing, e.time_s,
            std::string(event_name(e.cls)) + " from " + e.sensor + " at " + num(opening) + " mm");
      out.gripper = position(opening - config_.squeeze_mm, config_.close_speed_mmps, config_.hold_force_n);
      status_.target_opening_mm = out.gripper->opening_mm;
      status_.force_limit_n = out.gripper->force_n;
    }
    return out;
  }
  if (holding() && is_slip(e.cls) && config_.reaction != SlipReaction::None) {
    ++status_.slip_events;
    return tighten(e.time_s, std::string(event_name(e.cls)) + " detected on " + e.sensor);
  }
  return out;
}

ControllerOutput GraspController::on_forecast(const ForecastInput& f) {
  if (!holding() || config_.reaction != SlipReaction::Predicted) return {};
  const size_t n = std::min<size_t>(static_cast<size_t>(config_.forecast_horizons), f.classes.size());
  for (size_t h = 0; h < n; ++h) {
    const double conf = h < f.confidence.size() ? f.confidence[h] : 1.0;
    if (is_slip(f.classes[h]) && std::isfinite(conf) && conf >= config_.min_confidence) {
      ++status_.slip_forecasts;
      if (f.time_s - last_tighten_s_ < config_.forecast_refractory_s) {
        ++status_.refractory_forecasts;
        return {};
      }
      return tighten(f.time_s, std::string(event_name(f.classes[h])) + " predicted on " + f.sensor + " at horizon " +
                                   std::to_string(h + 1));
    }
  }
  return {};
}

ControllerOutput GraspController::tighten(double now_s, const std::string& why) {
  ControllerOutput out;
  if (now_s - last_tighten_s_ < config_.tighten_cooldown_s) return out;
  if (status_.tightenings >= config_.max_tightenings) return out;
  double base = status_.target_opening_mm;
  if (last_reading_) base = std::min(base, last_reading_->opening_mm);
  const double force = std::min(config_.max_force_n, status_.force_limit_n + config_.tighten_force_step_n);
  out.gripper = position(base - config_.tighten_step_mm, config_.close_speed_mmps, force);
  status_.target_opening_mm = out.gripper->opening_mm;
  status_.force_limit_n = force;
  ++status_.tightenings;
  last_tighten_s_ = now_s;
  status_.reason = "tightened: " + why;
  return out;
}

ControllerOutput GraspController::tick(double now_s) {
  ControllerOutput out;
  const double in_phase = now_s - status_.phase_since_s;
  switch (status_.phase) {
    case Phase::Closing:
      if (config_.mode == GraspMode::ClosedLoop && now_s - closing_since_s_ > config_.close_timeout_s) {
        enter(Phase::Failed, now_s, "no contact event within " + num(config_.close_timeout_s) + " s of closing");
      }
      break;
    case Phase::Squeezing:
      // Lift once the squeeze is done and settled (or after a generous timeout if the gripper never says so).
      if ((target_reached_ && in_phase >= config_.settle_s) || in_phase >= config_.settle_s + 2.0) {
        enter(Phase::Lifting, now_s, "lifting");
        out.arm = ArmCommand{config_.lift_height_mm};
      }
      break;
    case Phase::Lifting:
      if (in_phase >= config_.lift_time_s) enter(Phase::Holding, now_s, "lifted");
      break;
    case Phase::Holding:
      if (config_.hold_time_s > 0 && in_phase >= config_.hold_time_s) enter(Phase::Done, now_s, "held");
      break;
    default: break;
  }
  return out;
}

}  // namespace tactile::grasp
