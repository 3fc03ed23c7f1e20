#pragma once
// The status line a service reports per sensor in Diagnostics (no DDS): stale when no field arrived for a
// while, an error or warning for a few seconds after something went wrong (a field of the wrong grid, a
// window restart after a gap), otherwise OK with what the service is doing.
#include <cstdint>
#include <mutex>
#include <string>

namespace tactile::inference {

enum class HealthLevel : uint8_t { Ok = 0, Warn = 1, Error = 2, Stale = 3 };  ///< the Diagnostics levels

class SensorHealth {
 public:
  /// stale_after_ns: no input for longer is Stale; hold_ns: how long a warning or error stays shown.
  explicit SensorHealth(std::string input_topic, int64_t stale_after_ns = 1'000'000'000, int64_t hold_ns = 3'000'000'000)
      : topic_(std::move(input_topic)), stale_after_ns_(stale_after_ns), hold_ns_(hold_ns) {}

  /// Thread-safe. `now_ns` is a monotonic time (tactile::monotonic_ns in the services, anything in tests).
  void input(int64_t now_ns);
  void warn(int64_t now_ns, std::string message);
  void error(int64_t now_ns, std::string message);
  /// What the service does right now when nothing is wrong ("classifying: stable 0.93").
  void activity(std::string message);

  struct Status {
    HealthLevel level;
    std::string message;
  };
  Status status(int64_t now_ns) const;

 private:
  mutable std::mutex mutex_;
  std::string topic_;
  int64_t stale_after_ns_;
  int64_t hold_ns_;
  bool any_input_ = false;
  int64_t last_input_ns_ = 0;
  int64_t warn_ns_ = 0;
  int64_t error_ns_ = 0;
  bool has_warn_ = false;
  bool has_error_ = false;
  std::string warn_;
  std::string error_;
  std::string activity_ = "filling the window";
};

}  // namespace tactile::inference
