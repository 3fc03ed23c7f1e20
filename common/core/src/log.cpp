#include "tactile/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <cstdlib>

#include "tactile/core/error.hpp"
#include "tactile/core/time.hpp"

namespace tactile::log {

void init(const std::string& process, const std::string& level) {
  std::string lv = level;
  if (lv.empty()) {
    const char* env = std::getenv("TACTILE_LOG_LEVEL");
    lv = env ? env : "info";
  }
  const auto parsed = spdlog::level::from_str(lv);
  if (parsed == spdlog::level::off && lv != "off") {
    throw InvalidInput("unknown log level '" + lv + "' (use trace, debug, info, warn, error, critical or off)");
  }
  // Logs go to stderr: stdout belongs to a program's output (echo, hz, CSV, reports).
  static bool replaced = false;
  if (!replaced) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("tactile"));
    replaced = true;
  }
  spdlog::set_level(parsed);
  spdlog::set_pattern("[%H:%M:%S.%e] [" + process + "] [%^%l%$] %v");
}

bool RateLimiter::allow() {
  const int64_t now = monotonic_ns();
  int64_t last = last_ns_.load();
  if (now - last >= period_ns_ && last_ns_.compare_exchange_strong(last, now)) {
    last_suppressed_ = held_.exchange(0);
    return true;
  }
  held_.fetch_add(1);
  return false;
}

}  // namespace tactile::log
