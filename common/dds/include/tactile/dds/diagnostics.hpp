#pragma once
// Publishes tactile_msgs/Diagnostics on "diagnostics" about once per second for one process (and sensor):
// input/output rates, latency percentiles, counters of rejected input, a status level and message.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tactile/dds/pubsub.hpp"

namespace tactile::dds {

enum class Level : uint8_t { Ok = 0, Warn = 1, Error = 2, Stale = 3 };

class DiagnosticsReporter {
 public:
  /// inputs/outputs: the streams whose counters are reported (they must outlive the reporter).
  DiagnosticsReporter(Participant& participant, std::string process, std::string sensor,
                      std::vector<StreamStats*> inputs, std::vector<StreamStats*> outputs,
                      std::chrono::milliseconds period = std::chrono::milliseconds(1000));
  ~DiagnosticsReporter();

  /// Status shown in the next reports until changed.
  void set_status(Level level, std::string message);
  /// Extra counters (marker counts, frames lost, ...) called at each report.
  void set_counters(std::function<std::vector<std::pair<std::string, uint64_t>>()> fn);
  /// Report now (also done by the background thread every period).
  void report();

 private:
  Publisher<tactile_msgs::msg::Diagnostics> pub_;
  std::string process_;
  std::string sensor_;
  std::vector<StreamStats*> inputs_;
  std::vector<StreamStats*> outputs_;
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  Level level_ = Level::Ok;
  std::string message_ = "starting";
  std::function<std::vector<std::pair<std::string, uint64_t>>()> counters_;
  int64_t last_report_ns_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tactile::dds
