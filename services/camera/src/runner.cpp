#include "tactile/services/camera_runner.hpp"

#include <chrono>
#include <cmath>

#include "tactile/core/log.hpp"

namespace tactile::camera {

SourceRunner::SourceRunner(std::unique_ptr<FrameSource> source, RunnerOptions options, Sink sink)
    : source_(std::move(source)), options_(options), sink_(std::move(sink)) {
  rate_hz_ = options_.rate_hz > 0 ? options_.rate_hz : source_->rate_hz();
  if (!(rate_hz_ > 0) || !std::isfinite(rate_hz_)) rate_hz_ = 30.0;
}

SourceRunner::~SourceRunner() { stop(); }

void SourceRunner::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void SourceRunner::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

RunnerStats SourceRunner::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

bool SourceRunner::deliver(CapturedFrame& f, int64_t tick_ns) {
  bool keep_going = true;
  try {
    keep_going = sink_(f);
  } catch (const std::exception& e) {
    static log::RateLimiter limiter;
    if (limiter.allow()) spdlog::error("camera: handing a frame on failed: {}", e.what());
  }
  const int64_t now = monotonic_ns();
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.frames;
  stats_.last_frame_ns = now;
  stats_.failed = false;
  if (tick_ns > 0 && now - tick_ns > static_cast<int64_t>(0.5e9 / rate_hz_)) ++stats_.late;
  return keep_going;
}

void SourceRunner::run() {
  const int64_t period = static_cast<int64_t>(std::llround(1e9 / rate_hz_));
  int64_t next_tick = monotonic_ns();
  int64_t last_self_paced = 0;
  uint64_t index = 0;
  auto sleep_until_ns = [&](int64_t t) {
    // Sleep in slices so stop() is honoured quickly.
    while (!stop_) {
      const int64_t left = t - monotonic_ns();
      if (left <= 0) return;
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(left, 50'000'000)));
    }
  };
  while (!stop_) {
    const bool clocked = !source_->self_paced() && !options_.as_fast_as_consumed;
    if (clocked) {
      sleep_until_ns(next_tick);
      if (stop_) break;
    }
    // The capture instant: the tick for generated frames (stamped before the work of producing them).
    const Stamp tick_stamp = now_stamp();
    const int64_t tick_mono = clocked ? next_tick : 0;
    CapturedFrame f;
    ReadStatus st;
    try {
      st = source_->read(f);
    } catch (const std::exception& e) {
      st = ReadStatus::Failed;
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.error = e.what();
    }
    if (st == ReadStatus::Frame) {
      if (!source_->self_paced()) f.stamp = tick_stamp;
      f.index = index++;
      if (source_->self_paced()) {
        const int64_t now = monotonic_ns();
        if (last_self_paced > 0 && now - last_self_paced > period * 3 / 2) {
          std::lock_guard<std::mutex> lock(mutex_);
          stats_.dropped += static_cast<uint64_t>((now - last_self_paced + period / 2) / period - 1);
        }
        last_self_paced = now;
      }
      if (!deliver(f, tick_mono)) break;
    } else if (st == ReadStatus::Finished) {
      finished_ = true;
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.finished = true;
      break;
    } else if (st == ReadStatus::Failed) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.failures;
        stats_.failed = true;
        const auto e = source_->error();
        if (!e.empty()) stats_.error = e;
        if (stats_.error.empty()) stats_.error = "the source failed";
      }
      static log::RateLimiter limiter(5'000'000'000);
      if (limiter.allow()) spdlog::warn("camera: {}: {}; retrying", source_->describe(), stats().error);
      sleep_until_ns(monotonic_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(options_.retry).count());
      next_tick = monotonic_ns();
      last_self_paced = 0;
      continue;
    }
    if (clocked) {
      next_tick += period;
      const int64_t now = monotonic_ns();
      if (now - next_tick > period / 2) {
        // Behind schedule: skip the ticks that passed (a real camera drops them) instead of bursting.
        const int64_t missed = (now - next_tick + period / 2) / period;
        next_tick += missed * period;
        std::lock_guard<std::mutex> lock(mutex_);
        stats_.dropped += static_cast<uint64_t>(missed);
      }
    }
  }
}

}  // namespace tactile::camera
