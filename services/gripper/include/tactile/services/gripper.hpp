#pragma once
// tactile-gripper as a library: the DDS edge of a GripperDriver.
//   subscribes  gripper/command  (tactile_msgs/GripperCommand, reliable)
//               command          (tactile_msgs/Command, reliable): target "gripper" or "arm" or "scenario":
//                                  arm      lift <height_mm>           (simulation: the arm the gripper is on)
//                                  scenario add_weight <kg> [offset_mm] | reset [object]
//   publishes   gripper/state    (tactile_msgs/GripperState, state QoS) at rate_hz
//               tactile/<sensor>/contact_state (tactile_msgs/ContactState, sensor QoS) per finger, simulation only
//               optionally (truth_events) tactile/<sensor>/events and /forecast from the ground-truth STAND-IN
//               (model_name "ground_truth_stand_in"), for runs without the perception services
//               diagnostics
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tactile/dds/diagnostics.hpp"
#include "tactile/grasp/events.hpp"
#include "tactile/services/gripper_driver.hpp"

namespace tactile::services {

struct GripperServiceConfig {
  /// gripper/state rate, Hz (50..100 in the paper's setting; also the driver update rate).
  double rate_hz = 100.0;
  /// contact_state rate per finger, Hz (the camera's frame rate).
  double contact_rate_hz = 30.0;
  /// Simulation time per wall-clock second (1: real time).
  double time_scale = 1.0;
  /// Publish ground-truth stand-in events and forecasts (simulation only).
  bool truth_events = false;
  grasp::TruthSourceParams truth;
  /// Scheduled weights: seconds after start (or the last scenario reset) at which a weight is added.
  std::vector<double> weight_times_s;
  double weight_kg = 0.1;
  double weight_offset_mm = 0.0;
  void validate() const;
};

class GripperService {
 public:
  /// Starts the periodic thread. Throws InvalidInput on a bad config, DdsError on DDS failures.
  GripperService(dds::Participant& participant, GripperServiceConfig config, std::unique_ptr<GripperDriver> driver);
  ~GripperService();
  GripperService(const GripperService&) = delete;
  GripperService& operator=(const GripperService&) = delete;

  /// Commands accepted / rejected so far.
  uint64_t commands() const { return commands_.load(); }
  uint64_t rejected() const { return rejected_.load(); }

 private:
  void loop();
  void on_command(const tactile_msgs::msg::GripperCommand& m);
  void on_control(const tactile_msgs::msg::Command& m);
  void publish_state(const grasp::GripperReading& r);

  dds::Participant& participant_;
  GripperServiceConfig config_;
  std::unique_ptr<GripperDriver> driver_;
  std::mutex mutex_;  // guards driver_, truth_, scenario_t_
  grasp::GroundTruthEventSource truth_;
  double sim_t_ = 0.0, scenario_t_ = 0.0, next_contact_t_ = 0.0;
  size_t next_weight_ = 0;
  std::atomic<uint64_t> commands_{0}, rejected_{0};
  std::atomic<bool> stop_{false};

  dds::Publisher<tactile_msgs::msg::GripperState> state_pub_;
  std::vector<std::unique_ptr<dds::Publisher<tactile_msgs::msg::ContactState>>> contact_pubs_;
  std::vector<std::unique_ptr<dds::Publisher<tactile_msgs::msg::ContactEvent>>> event_pubs_;
  std::vector<std::unique_ptr<dds::Publisher<tactile_msgs::msg::ContactForecast>>> forecast_pubs_;
  std::vector<std::string> sensors_;
  dds::Subscriber<tactile_msgs::msg::GripperCommand> command_sub_;
  dds::Subscriber<tactile_msgs::msg::Command> control_sub_;
  std::unique_ptr<dds::DiagnosticsReporter> diag_;
  std::thread thread_;
};

}  // namespace tactile::services
