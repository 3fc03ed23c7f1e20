#pragma once
// The DDS side the classifier and predictor services share: per sensor, a subscriber on
// tactile/<sensor>/displacement (QoS sensor) feeding an inference::EventStream, a worker thread that runs the
// service's model(s) on each due window and publishes, a Diagnostics reporter (process, sensor) with the
// window's counters, forward-time percentiles and a status line, and nothing else. The service says what to
// do with a window through a SensorOutput.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tactile/dds/diagnostics.hpp"
#include "tactile/inference/health.hpp"
#include "tactile/inference/window.hpp"

namespace tactile::services {

/// A due window of one sensor, as handed to the worker.
struct WindowJob {
  std::string sensor;
  std::string frame_id;         ///< header.frame_id of the newest field
  inference::Sampled window;    ///< the frames the window config samples (model rate, or twice it), oldest first
  int64_t newest_stamp_ns = 0;  ///< header.stamp of the newest field
  int64_t received_mono_ns = 0; ///< when the newest field arrived (monotonic)
  /// Diagnostics latency of an output published now: from the newest field's stamp (wall clock) if that is
  /// plausible (0..60 s ago), else from its arrival in this process (replayed or simulated stamps).
  int64_t latency_ns() const;
};

struct PipelineContext {
  inference::DurationStats& forward;  ///< add the forward time of each model run
  inference::SensorHealth& health;    ///< activity() / warn() / error()
};

/// What a service does with a due window: run its model(s), publish. Called on the sensor's worker thread.
class SensorOutput {
 public:
  virtual ~SensorOutput() = default;
  virtual void handle(const WindowJob& job, PipelineContext& ctx) = 0;
  /// The output streams, for Diagnostics (they must live as long as the output).
  virtual std::vector<dds::StreamStats*> streams() = 0;
};

struct PipelineOptions {
  std::string process = "classifier";  ///< Diagnostics process name
  std::vector<std::string> sensors = {"left"};
  std::string input_leaf = "displacement";  ///< input topic tactile/<sensor>/<input_leaf>
  inference::WindowConfig window;           ///< complete: stride, frames and grid already set from the model(s)
  int every = 2;                            ///< an output every `every` accepted fields
  std::chrono::milliseconds diagnostics_period{1000};
  double stale_after_s = 1.0;  ///< Diagnostics level STALE after this long without a field
  /// Throws InvalidInput naming the bad value (sensor names, duplicates, window, every).
  void validate() const;
};

/// Per-sensor numbers, for tests and logs.
struct SensorCounters {
  uint64_t received = 0;   ///< fields that passed message validation (tactile::dds::validate)
  inference::WindowCounters window;
  uint64_t jobs = 0;       ///< windows handed to the worker
  uint64_t skipped_busy = 0;  ///< windows dropped because a newer one arrived before the worker was free
  uint64_t failed = 0;     ///< windows whose handling threw
};

class SensorPipeline {
 public:
  using OutputFactory = std::function<std::unique_ptr<SensorOutput>(const std::string& sensor)>;
  /// Creates every sensor's output (factory), worker, reporter, then its subscriber (last, so no field
  /// arrives before the rest exists). Throws InvalidInput for bad options, DdsError if DDS refuses.
  SensorPipeline(dds::Participant& participant, PipelineOptions options, const OutputFactory& make_output);
  ~SensorPipeline();
  SensorPipeline(const SensorPipeline&) = delete;
  SensorPipeline& operator=(const SensorPipeline&) = delete;

  const PipelineOptions& options() const { return options_; }
  /// Throws InvalidInput for a sensor this pipeline does not serve.
  SensorCounters counters(const std::string& sensor) const;
  /// Blocks until every worker is idle (tests, benchmarks).
  void wait_idle();
  /// Number of matched publishers of each sensor's input.
  int input_matched(const std::string& sensor) const;

 private:
  struct Sensor;
  const Sensor& find(const std::string& sensor) const;
  void housekeeping();

  PipelineOptions options_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::atomic<bool> stop_{false};
  std::thread housekeeper_;
};

}  // namespace tactile::services
