#pragma once
// tactile-orchestrator as a library: the DDS edge of tactile::grasp::GraspController.
//   subscribes  tactile/<sensor>/events    (tactile_msgs/ContactEvent, reliable)   per configured sensor
//               tactile/<sensor>/forecast  (tactile_msgs/ContactForecast, reliable)
//               gripper/state              (tactile_msgs/GripperState, state)
//               command                    (tactile_msgs/Command, reliable), target "orchestrator":
//                 grasp [opening_mm] | release | reset | mode closed_loop|open_loop | reaction none|detected|predicted
//   publishes   gripper/command            (tactile_msgs/GripperCommand, reliable)
//               command                    target "arm", verb "lift", argument "<height_mm>"
//               orchestrator/state         (tactile_msgs/OrchestratorState, state QoS): phase and its name, the
//                                          reason of the last transition, mode, reaction, grasps, tightenings,
//                                          slip events/forecasts acted on, target opening, force limit, contact
//                                          opening; on every transition and at about 2 Hz
//               diagnostics                (health: rates of every input and output, ERROR while FAILED)
// Every input is timed by its arrival (monotonic clock), so clocks of other machines do not matter.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tactile/dds/diagnostics.hpp"
#include "tactile/grasp/controller.hpp"

namespace tactile::services {

struct OrchestratorConfig {
  std::vector<std::string> sensors = {"left", "right"};
  grasp::ControllerConfig controller;
  /// Start a grasp once the gripper state is seen and, unless the grasp needs no perception (open loop without
  /// slip reaction), every sensor's latest event is noncontact and at most perception_timeout_s old (the
  /// displacement service has its reference of the untouched gel and the classifier runs). Open loop needs
  /// open_loop_opening_mm.
  bool auto_start = false;
  double perception_timeout_s = 1.0;
  std::optional<double> open_loop_opening_mm;
  /// orchestrator/state and tick rate, Hz.
  double rate_hz = 20.0;
  void validate() const;
};

class OrchestratorService {
 public:
  OrchestratorService(dds::Participant& participant, OrchestratorConfig config);
  ~OrchestratorService();
  OrchestratorService(const OrchestratorService&) = delete;
  OrchestratorService& operator=(const OrchestratorService&) = delete;

  grasp::ControllerStatus status() const;
  /// Starts a grasp (as the "grasp" command does).
  void start(std::optional<double> opening_mm = std::nullopt);

 private:
  double now_s() const;
  void apply(const grasp::ControllerOutput& out);
  void publish_state();
  void on_control(const tactile_msgs::msg::Command& m);
  void loop();
  /// Empty if perception is ready for an auto-start, else what is awaited (mutex_ held).
  std::string perception_wait() const;

  OrchestratorConfig config_;
  int64_t t0_ns_;
  mutable std::mutex mutex_;
  grasp::GraspController controller_;
  bool seen_gripper_ = false;
  bool started_once_ = false;
  uint64_t grasps_ = 0;
  std::string last_state_;
  struct LastEvent {
    double time_s = -1;
    EventClass cls = EventClass::Noncontact;
  };
  std::vector<LastEvent> last_event_;  ///< per configured sensor (guarded by mutex_)
  std::string waiting_;                ///< what an auto-start waits for, empty if nothing (guarded by mutex_)
  bool state_dirty_ = false;  ///< a transition not yet on orchestrator/state (guarded by mutex_)
  std::atomic<bool> stop_{false};

  dds::Publisher<tactile_msgs::msg::GripperCommand> gripper_pub_;
  dds::Publisher<tactile_msgs::msg::Command> arm_pub_;
  dds::Publisher<tactile_msgs::msg::OrchestratorState> state_pub_;
  std::vector<std::unique_ptr<dds::Subscriber<tactile_msgs::msg::ContactEvent>>> event_subs_;
  std::vector<std::unique_ptr<dds::Subscriber<tactile_msgs::msg::ContactForecast>>> forecast_subs_;
  std::unique_ptr<dds::Subscriber<tactile_msgs::msg::GripperState>> gripper_sub_;
  std::unique_ptr<dds::Subscriber<tactile_msgs::msg::Command>> control_sub_;
  std::unique_ptr<dds::DiagnosticsReporter> diag_;
  std::thread thread_;
};

}  // namespace tactile::services
