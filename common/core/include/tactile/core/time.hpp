#pragma once
// Time stamps as ROS 2 carries them (builtin_interfaces/msg/Time), and conversions.
#include <chrono>
#include <cstdint>

namespace tactile {

struct Stamp {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  bool operator==(const Stamp&) const = default;
};

/// Wall-clock now (system_clock, as ROS 2 stamps camera images).
Stamp now_stamp();
int64_t to_nanoseconds(Stamp s);
Stamp from_nanoseconds(int64_t ns);
inline double to_seconds(Stamp s) { return static_cast<double>(to_nanoseconds(s)) * 1e-9; }
/// Monotonic nanoseconds, for measuring durations and rates.
int64_t monotonic_ns();

}  // namespace tactile
