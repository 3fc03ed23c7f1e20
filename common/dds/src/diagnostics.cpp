#include "tactile/dds/diagnostics.hpp"

#include <algorithm>

#include "tactile/dds/convert.hpp"

namespace tactile::dds {

void StreamStats::received() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.received;
}

void StreamStats::rejected(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.rejected;
  ++s_.rejected_by_reason[reason];
}

void StreamStats::published() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.published;
}

void StreamStats::lost(uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  s_.lost += n;
}

void StreamStats::latency(int64_t ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (s_.latencies_ns.size() < 100000) s_.latencies_ns.push_back(ns);
}

StreamStats::Snapshot StreamStats::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  Snapshot out = s_;
  out.received_delta = s_.received - last_received_;
  out.published_delta = s_.published - last_published_;
  last_received_ = s_.received;
  last_published_ = s_.published;
  s_.latencies_ns.clear();
  return out;
}

double percentile(std::vector<int64_t> v, double p) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

DiagnosticsReporter::DiagnosticsReporter(Participant& participant, std::string process, std::string sensor,
                                         std::vector<StreamStats*> inputs, std::vector<StreamStats*> outputs,
                                         std::chrono::milliseconds period)
    : pub_(participant, "diagnostics", qos(QosPreset::Reliable)), process_(std::move(process)),
      sensor_(std::move(sensor)), inputs_(std::move(inputs)), outputs_(std::move(outputs)), period_(period),
      last_report_ns_(monotonic_ns()) {
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      const int64_t deadline = monotonic_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(period_).count();
      while (!stop_.load() && monotonic_ns() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (!stop_.load()) report();
    }
  });
}

DiagnosticsReporter::~DiagnosticsReporter() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void DiagnosticsReporter::set_status(Level level, std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  level_ = level;
  message_ = std::move(message);
}

void DiagnosticsReporter::set_counters(std::function<std::vector<std::pair<std::string, uint64_t>>()> fn) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_ = std::move(fn);
}

void DiagnosticsReporter::report() {
  std::lock_guard<std::mutex> lock(mutex_);
  const int64_t now = monotonic_ns();
  const double dt = std::max(1e-3, static_cast<double>(now - last_report_ns_) * 1e-9);
  last_report_ns_ = now;
  tactile_msgs::msg::Diagnostics d;
  d.header().stamp(to_msg(now_stamp()));
  d.process(process_);
  d.sensor(sensor_);
  d.level(static_cast<uint8_t>(level_));
  d.message(message_);
  uint64_t in_delta = 0, out_delta = 0, received = 0, published = 0, rejected = 0, lost = 0;
  std::vector<int64_t> lat;
  std::map<std::string, uint64_t> reasons;
  for (auto* s : inputs_) {
    auto snap = s->take();
    in_delta += snap.received_delta;
    received += snap.received;
    rejected += snap.rejected;
    lost += snap.lost;
    for (auto& [k, v] : snap.rejected_by_reason) reasons["rejected_" + k] += v;
    lat.insert(lat.end(), snap.latencies_ns.begin(), snap.latencies_ns.end());
  }
  for (auto* s : outputs_) {
    auto snap = s->take();
    out_delta += snap.published_delta;
    published += snap.published;
    lat.insert(lat.end(), snap.latencies_ns.begin(), snap.latencies_ns.end());
  }
  d.input_rate_hz(static_cast<float>(static_cast<double>(in_delta) / dt));
  d.output_rate_hz(static_cast<float>(static_cast<double>(out_delta) / dt));
  d.latency_p50_ms(static_cast<float>(percentile(lat, 50) * 1e-6));
  d.latency_p90_ms(static_cast<float>(percentile(lat, 90) * 1e-6));
  d.latency_p99_ms(static_cast<float>(percentile(lat, 99) * 1e-6));
  d.received(received);
  d.published(published);
  d.rejected(rejected);
  if (!inputs_.empty()) reasons["lost"] = lost;  // samples the middleware lost before the callback saw them
  for (auto& [k, v] : reasons) {
    tactile_msgs::msg::Counter c;
    c.name(k);
    c.value(v);
    d.counters().push_back(c);
  }
  if (counters_) {
    for (auto& [k, v] : counters_()) {
      tactile_msgs::msg::Counter c;
      c.name(k);
      c.value(v);
      d.counters().push_back(c);
    }
  }
  pub_.publish(d);
}

}  // namespace tactile::dds
