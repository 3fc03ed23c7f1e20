#include "tactile/inference/health.hpp"

#include <cstdio>

namespace tactile::inference {

void SensorHealth::input(int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  any_input_ = true;
  last_input_ns_ = now_ns;
}

void SensorHealth::warn(int64_t now_ns, std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  has_warn_ = true;
  warn_ns_ = now_ns;
  warn_ = std::move(message);
}

void SensorHealth::error(int64_t now_ns, std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  has_error_ = true;
  error_ns_ = now_ns;
  error_ = std::move(message);
}

void SensorHealth::activity(std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  activity_ = std::move(message);
}

SensorHealth::Status SensorHealth::status(int64_t now_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!any_input_) return {HealthLevel::Stale, "no field received on '" + topic_ + "' yet"};
  if (now_ns - last_input_ns_ > stale_after_ns_) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f s", static_cast<double>(now_ns - last_input_ns_) * 1e-9);
    return {HealthLevel::Stale, "no field on '" + topic_ + "' for " + buf};
  }
  if (has_error_ && now_ns - error_ns_ <= hold_ns_) return {HealthLevel::Error, error_};
  if (has_warn_ && now_ns - warn_ns_ <= hold_ns_) return {HealthLevel::Warn, warn_};
  return {HealthLevel::Ok, activity_};
}

}  // namespace tactile::inference
