#pragma once
// Runs one FrameSource on a thread of its own and hands every frame to a sink, paced the way the source
// needs (no DDS here):
//   - sources the caller paces (simulator, files, folders): a frame per tick of a fixed-rate clock. The
//     frame's stamp is its tick (the simulated shutter time, system clock); a frame handed over more than
//     half a period after its tick counts as late; ticks skipped because the source or sink was too slow
//     count as dropped (the schedule never piles up, like a real camera);
//   - self-paced sources (V4L2): read() blocks and stamps; gaps of more than 1.5 periods count as dropped;
//   - paced by the consumer (as_fast_as_consumed): the next frame is read as soon as the sink returns
//     (the sink blocks until the previous frame was taken), no clock.
// A source that fails is retried every retry period; the runner never throws out of its thread.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "tactile/services/camera_source.hpp"

namespace tactile::camera {

struct RunnerOptions {
  /// Frames per second; <= 0: the source's rate_hz().
  double rate_hz = 0.0;
  bool as_fast_as_consumed = false;
  /// Wait between attempts to read again from a failed source.
  std::chrono::milliseconds retry{500};
};

/// Counters and health of a runner, safe to read from any thread.
struct RunnerStats {
  uint64_t frames = 0;
  uint64_t dropped = 0;
  uint64_t late = 0;
  uint64_t failures = 0;
  /// Monotonic time of the last frame handed to the sink (0: none yet).
  int64_t last_frame_ns = 0;
  bool finished = false;
  bool failed = false;  ///< the last read failed
  std::string error;    ///< the last failure's message
};

class SourceRunner {
 public:
  /// Returns false to stop the runner.
  using Sink = std::function<bool(CapturedFrame&)>;
  SourceRunner(std::unique_ptr<FrameSource> source, RunnerOptions options, Sink sink);
  ~SourceRunner();  ///< stops and joins
  SourceRunner(const SourceRunner&) = delete;
  SourceRunner& operator=(const SourceRunner&) = delete;

  void start();
  void stop();
  RunnerStats stats() const;
  double rate_hz() const { return rate_hz_; }
  FrameSource& source() { return *source_; }
  bool finished() const { return finished_.load(); }

 private:
  void run();
  bool deliver(CapturedFrame& f, int64_t tick_ns);

  std::unique_ptr<FrameSource> source_;
  RunnerOptions options_;
  Sink sink_;
  double rate_hz_;
  mutable std::mutex mutex_;
  RunnerStats stats_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::thread thread_;
};

}  // namespace tactile::camera
