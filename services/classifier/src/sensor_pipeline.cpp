#include "tactile/services/sensor_pipeline.hpp"

#include <cstdio>
#include <set>

#include "tactile/core/log.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/inference/worker.hpp"

namespace tactile::services {

namespace td = tactile::dds;
using FieldMsg = tactile_msgs::msg::DisplacementField;

int64_t WindowJob::latency_ns() const {
  const int64_t d = to_nanoseconds(now_stamp()) - newest_stamp_ns;
  if (d >= 0 && d <= 60'000'000'000) return d;
  return monotonic_ns() - received_mono_ns;
}

void PipelineOptions::validate() const {
  if (process.empty()) throw InvalidInput("pipeline: empty process name");
  if (sensors.empty()) throw InvalidInput(process + ": no sensor given (--sensor NAME)");
  std::set<std::string> seen;
  for (const auto& s : sensors) {
    td::check_sensor_name(s);
    if (!seen.insert(s).second) throw InvalidInput(process + ": sensor '" + s + "' given twice");
  }
  if (input_leaf.empty()) throw InvalidInput(process + ": empty input topic leaf");
  window.validate();
  if (every < 1) throw InvalidInput(process + ": --every " + std::to_string(every) + " must be >= 1");
  if (!(stale_after_s > 0.0)) throw InvalidInput(process + ": stale-after " + std::to_string(stale_after_s) + " s must be > 0");
  if (diagnostics_period.count() < 10)
    throw InvalidInput(process + ": diagnostics period " + std::to_string(diagnostics_period.count()) + " ms must be >= 10");
}

struct SensorPipeline::Sensor {
  Sensor(const PipelineOptions& o, std::string n)
      : name(std::move(n)), topic(td::sensor_topic(name, o.input_leaf)),
        health(topic, static_cast<int64_t>(o.stale_after_s * 1e9)), stream(o.window, o.every) {}
  std::string name;
  std::string topic;
  inference::DurationStats forward;
  inference::SensorHealth health;
  mutable std::mutex mutex;  // guards stream (DDS callback vs Diagnostics)
  inference::EventStream stream;
  log::RateLimiter limiter;
  // Destroyed in reverse order: the reporter (reads the subscriber's stats), the subscriber (no callback after),
  // the worker (finishes its job), the output (its publishers).
  std::unique_ptr<SensorOutput> output;
  std::unique_ptr<inference::LatestWorker<WindowJob>> worker;
  std::unique_ptr<td::Subscriber<FieldMsg>> sub;
  std::unique_ptr<td::DiagnosticsReporter> diag;
  inference::HealthLevel shown_level = inference::HealthLevel::Stale;
  std::string shown_message;

  void on_field(const FieldMsg& m) {
    const int64_t now = monotonic_ns();
    health.input(now);
    const Field f = td::from_msg(m);
    const int64_t stamp = to_nanoseconds(td::from_msg(m.header().stamp()));
    std::optional<WindowJob> job;
    inference::PushStatus status;
    std::string event;
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto step = stream.push(f, stamp);
      status = step.status;
      if (status != inference::PushStatus::Accepted) event = stream.window().last_event();
      if (step.window) {
        job = WindowJob{name, m.header().frame_id(), std::move(*step.window), stamp, now};
      }
    }
    if (status == inference::PushStatus::WrongGrid || status == inference::PushStatus::Invalid) {
      health.error(now, event);
    } else if (status != inference::PushStatus::Accepted) {
      health.warn(now, event);
    }
    if (status != inference::PushStatus::Accepted && limiter.allow()) {
      spdlog::warn("{}: {} ({} similar messages held back)", topic, event, limiter.suppressed());
    }
    if (job) worker->submit(std::move(*job));
  }

  std::vector<std::pair<std::string, uint64_t>> counters() {
    std::vector<std::pair<std::string, uint64_t>> c;
    inference::WindowCounters w;
    {
      std::lock_guard<std::mutex> lock(mutex);
      w = stream.window().counters();
    }
    c.emplace_back("window_accepted", w.accepted);
    c.emplace_back("window_duplicate", w.duplicate);
    c.emplace_back("window_out_of_order", w.out_of_order);
    c.emplace_back("window_wrong_grid", w.wrong_grid);
    c.emplace_back("window_invalid", w.invalid);
    c.emplace_back("window_reset_gap", w.reset_gap);
    c.emplace_back("window_reset_grid", w.reset_grid);
    c.emplace_back("window_reset_backwards", w.reset_backwards);
    c.emplace_back("window_interpolated_frames", w.interpolated);
    c.emplace_back("windows", worker->submitted());
    c.emplace_back("skipped_busy", worker->replaced());
    c.emplace_back("inference_failed", worker->failed());
    const auto fw = forward.take();
    c.emplace_back("forward_count", fw.count);
    c.emplace_back("forward_p50_us", static_cast<uint64_t>(fw.p50_ns / 1000));
    c.emplace_back("forward_p90_us", static_cast<uint64_t>(fw.p90_ns / 1000));
    c.emplace_back("forward_p99_us", static_cast<uint64_t>(fw.p99_ns / 1000));
    c.emplace_back("forward_max_us", static_cast<uint64_t>(fw.max_ns / 1000));
    return c;
  }
};

SensorPipeline::SensorPipeline(td::Participant& participant, PipelineOptions options, const OutputFactory& make_output)
    : options_(std::move(options)) {
  options_.validate();
  for (const auto& name : options_.sensors) {
    auto s = std::make_unique<Sensor>(options_, name);
    Sensor* sp = s.get();
    s->output = make_output(name);
    if (!s->output) throw InvalidInput(options_.process + ": no output for sensor '" + name + "'");
    PipelineContext ctx{sp->forward, sp->health};
    s->worker = std::make_unique<inference::LatestWorker<WindowJob>>(
        [sp, ctx](WindowJob& job) mutable { sp->output->handle(job, ctx); },
        [sp, process = options_.process](const std::string& e) {
          sp->health.error(monotonic_ns(), "inference failed: " + e);
          if (sp->limiter.allow()) spdlog::error("{} {}: inference failed: {}", process, sp->name, e);
        });
    s->sub = std::make_unique<td::Subscriber<FieldMsg>>(participant, s->topic, td::qos(td::QosPreset::Sensor),
                                                        [sp](const FieldMsg& m, const td::ReceiveInfo&) { sp->on_field(m); });
    std::vector<td::StreamStats*> outs = s->output->streams();
    s->diag = std::make_unique<td::DiagnosticsReporter>(participant, options_.process, name,
                                                        std::vector<td::StreamStats*>{&s->sub->stats()}, outs,
                                                        options_.diagnostics_period);
    s->diag->set_counters([sp] { return sp->counters(); });
    sensors_.push_back(std::move(s));
  }
  housekeeper_ = std::thread([this] { housekeeping(); });
}

SensorPipeline::~SensorPipeline() {
  stop_.store(true);
  if (housekeeper_.joinable()) housekeeper_.join();
  // Each sensor's members go in the order documented in Sensor.
  while (!sensors_.empty()) sensors_.pop_back();
}

void SensorPipeline::housekeeping() {
  while (!stop_.load()) {
    for (auto& s : sensors_) {
      auto st = s->health.status(monotonic_ns());
      if (st.level != s->shown_level || st.message != s->shown_message) {
        s->diag->set_status(static_cast<td::Level>(st.level), st.message);
        s->shown_level = st.level;
        s->shown_message = st.message;
      }
    }
    for (int i = 0; i < 10 && !stop_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

const SensorPipeline::Sensor& SensorPipeline::find(const std::string& sensor) const {
  for (const auto& s : sensors_)
    if (s->name == sensor) return *s;
  throw InvalidInput(options_.process + ": does not serve sensor '" + sensor + "'");
}

SensorCounters SensorPipeline::counters(const std::string& sensor) const {
  const Sensor& s = find(sensor);
  SensorCounters c;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    c.window = s.stream.window().counters();
  }
  c.jobs = s.worker->submitted();
  c.skipped_busy = s.worker->replaced();
  c.failed = s.worker->failed();
  // StreamStats has no const reader; the window counters say what the service did with each field.
  c.received = c.window.accepted + c.window.duplicate + c.window.out_of_order + c.window.wrong_grid + c.window.invalid;
  return c;
}

void SensorPipeline::wait_idle() {
  for (auto& s : sensors_) s->worker->wait_idle();
}

int SensorPipeline::input_matched(const std::string& sensor) const { return find(sensor).sub->matched(); }

}  // namespace tactile::services
