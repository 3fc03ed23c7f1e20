#include "tactile/core/time.hpp"

namespace tactile {

int64_t to_nanoseconds(Stamp s) { return static_cast<int64_t>(s.sec) * 1'000'000'000 + s.nanosec; }

Stamp from_nanoseconds(int64_t ns) {
  int64_t sec = ns / 1'000'000'000;
  int64_t rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  return Stamp{static_cast<int32_t>(sec), static_cast<uint32_t>(rem)};
}

Stamp now_stamp() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  return from_nanoseconds(ns);
}

int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace tactile
