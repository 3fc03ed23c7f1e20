#pragma once
// The grasp orchestrator of the paper (Sec. 4.3) as a pure, deterministic state machine. It knows nothing of
// DDS or of the simulation: it is fed gripper readings, contact events and contact forecasts (plain types)
// and returns the gripper and arm commands to send.
//
//   closed loop:  PRE_OPEN -> CLOSING (slowly, low force limit) until a "making_contact" event
//                 -> SQUEEZING (close a little further, hold force limit) -> LIFTING -> HOLDING -> DONE
//   open loop:    CLOSING to a given opening (the measured opening + noise in the experiment) -> LIFTING ...
//   while LIFTING/HOLDING: a detected slip event (translational/rotational slip, rolling) or, with slip
//   prediction, a forecast of one, tightens the grip (the target opening one step smaller, the force limit
//   one step higher), at most once per cooldown; forecasts whose history holds the last tightening are ignored.
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/grasp/gripper.hpp"

namespace tactile::grasp {

enum class GraspMode : uint8_t { ClosedLoop = 0, OpenLoop = 1 };
/// How the orchestrator reacts to slip while holding: not at all, to detected slip, or to detected and
/// predicted slip.
enum class SlipReaction : uint8_t { None = 0, Detected = 1, Predicted = 2 };
enum class Phase : uint8_t { Idle, PreOpen, Closing, Squeezing, Lifting, Holding, Releasing, Done, Failed };

/// "closed_loop"/"open_loop"; "none"/"detected"/"predicted"; "idle", "pre_open", ... Parsers throw
/// InvalidInput naming the value.
const char* mode_name(GraspMode m);
const char* reaction_name(SlipReaction r);
const char* phase_name(Phase p);
GraspMode parse_mode(std::string_view s);
SlipReaction parse_reaction(std::string_view s);

struct ControllerConfig {
  GraspMode mode = GraspMode::ClosedLoop;
  SlipReaction reaction = SlipReaction::Predicted;
  /// Closed loop: opening the fingers start closing from, and the closing speed and force limit.
  double pre_grasp_opening_mm = 85.0;
  double open_speed_mmps = 150.0;
  double close_speed_mmps = 20.0;
  double close_force_n = 20.0;
  /// Closing gives up (FAILED) below this opening without a contact event.
  double min_opening_mm = 0.0;
  /// Closing gives up after this long without a contact event, s.
  double close_timeout_s = 6.0;
  /// Events that count as "contact made" while closing, the confidence they need, and how many distinct
  /// sensors must report one.
  std::set<EventClass> contact_events = {EventClass::MakingContact};
  double min_confidence = 0.5;
  int contact_sensors_required = 1;
  /// Closed loop: after contact, close this much further with this force limit.
  double squeeze_mm = 1.0;
  double hold_force_n = 40.0;
  /// Open loop: speed toward the given opening.
  double open_loop_speed_mmps = 50.0;
  /// Wait after the squeeze (or after reaching the open-loop target) before lifting, s.
  double settle_s = 0.3;
  /// Arm lift height (mm) and the time the lift takes before HOLDING, s.
  double lift_height_mm = 100.0;
  double lift_time_s = 2.5;
  /// Time in HOLDING before DONE (the grip is kept in DONE too and still reacts to slip); <= 0: never DONE.
  double hold_time_s = 2.0;
  /// Tightening on slip.
  double tighten_step_mm = 1.0;
  double tighten_force_step_n = 10.0;
  double max_force_n = 235.0;
  double tighten_cooldown_s = 0.25;
  /// Forecasts made within this long after a tightening are not acted on (still counted): the predictor's
  /// history (10 frames at stride 2 = 0.66 s at 30 Hz) then contains the tightening's own field change, which
  /// it reads as the start of slip, and each tightening would call for the next. Detected slip still reacts.
  /// 0: off.
  double forecast_refractory_s = 0.7;
  int max_tightenings = 30;
  /// Forecast horizons (1..) whose predicted class counts as predicted slip.
  int forecast_horizons = 5;
  /// Throws InvalidInput naming the bad field.
  void validate() const;
};

/// A classifier's decision (tactile_msgs/ContactEvent as plain data).
struct EventInput {
  std::string sensor;
  EventClass cls = EventClass::Noncontact;
  double confidence = 1.0;
  double time_s = 0.0;
};
/// A predictor's forecast (tactile_msgs/ContactForecast): class and its probability per horizon 1..H.
struct ForecastInput {
  std::string sensor;
  std::vector<EventClass> classes;
  std::vector<double> confidence;
  double time_s = 0.0;
};

/// Arm command: lift to this height above the grasp start, mm (0: lower).
struct ArmCommand {
  double height_mm = 0.0;
  bool operator==(const ArmCommand&) const = default;
};

struct ControllerOutput {
  std::optional<GripperCommand> gripper;
  std::optional<ArmCommand> arm;
  bool empty() const { return !gripper && !arm; }
};

struct ControllerStatus {
  Phase phase = Phase::Idle;
  GraspMode mode = GraspMode::ClosedLoop;
  SlipReaction reaction = SlipReaction::Predicted;
  double phase_since_s = 0.0;
  /// When the contact event arrived (closed loop), NaN before.
  double contact_time_s = 0.0;
  double contact_opening_mm = 0.0;
  int tightenings = 0;
  int slip_events = 0;
  int slip_forecasts = 0;
  /// Slip forecasts not acted on because they came within forecast_refractory_s of a tightening.
  int refractory_forecasts = 0;
  double target_opening_mm = 0.0;
  double force_limit_n = 0.0;
  /// Why the last transition happened ("making_contact from left", "closed to 0 mm without contact", ...).
  std::string reason;
};

class GraspController {
 public:
  /// Throws InvalidInput on a bad config.
  explicit GraspController(ControllerConfig config);

  /// Starts a grasp in the configured mode. Open loop: opening_mm is the target opening (required); closed
  /// loop: opening_mm, if given, replaces pre_grasp_opening_mm. Throws InvalidInput for a missing or bad opening.
  ControllerOutput start(double now_s, std::optional<double> opening_mm = std::nullopt);
  /// Opens the gripper and lowers the arm (RELEASING, then IDLE once open).
  ControllerOutput release(double now_s);
  /// Back to IDLE without commands.
  void reset();

  ControllerOutput on_gripper(const GripperReading& r);
  ControllerOutput on_event(const EventInput& e);
  ControllerOutput on_forecast(const ForecastInput& f);
  /// Time-driven transitions (settle, lift, hold, timeouts); call regularly.
  ControllerOutput tick(double now_s);

  const ControllerStatus& status() const { return status_; }
  Phase phase() const { return status_.phase; }
  const ControllerConfig& config() const { return config_; }

 private:
  void enter(Phase p, double now_s, std::string reason);
  GripperCommand position(double opening_mm, double speed, double force) const;
  ControllerOutput tighten(double now_s, const std::string& why);
  bool holding() const;

  ControllerConfig config_;
  ControllerStatus status_;
  std::optional<GripperReading> last_reading_;
  std::set<std::string> contact_sensors_;
  double closing_since_s_ = 0.0;
  double last_tighten_s_ = -1e9;
  bool target_reached_ = false;
  double pre_grasp_mm_ = 85.0;
};

}  // namespace tactile::grasp
