#pragma once
// Logging: spdlog with the process name in every line, and a rate limiter for messages that could
// otherwise flood the log (an invalid message arriving at 30 Hz is logged at most once per second).
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdint>
#include <string>

namespace tactile::log {

/// Sets the pattern "[time] [process] [level] message" and the level ("trace".."off"; from
/// TACTILE_LOG_LEVEL if level is empty). Throws InvalidInput on an unknown level name.
void init(const std::string& process, const std::string& level = {});

/// Lets one message through per period; counts the ones it held back.
class RateLimiter {
 public:
  explicit RateLimiter(int64_t period_ns = 1'000'000'000) : period_ns_(period_ns) {}
  /// True if a message may be logged now; suppressed() then tells how many were held back since.
  bool allow();
  uint64_t suppressed() const { return last_suppressed_; }

 private:
  int64_t period_ns_;
  std::atomic<int64_t> last_ns_{INT64_MIN / 2};
  std::atomic<uint64_t> held_{0};
  uint64_t last_suppressed_ = 0;
};

}  // namespace tactile::log
