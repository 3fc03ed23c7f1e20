#include "tactile/services/displacement.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "tactile/core/error.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/naming.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/dds/qos.hpp"
#include "tactile/tracking/visualize.hpp"

namespace tactile::services {

namespace td = tactile::dds;

void DisplacementConfig::validate() const {
  if (sensors.empty()) throw InvalidInput("displacement: no sensor to serve");
  for (const auto& s : sensors) td::check_sensor_name(s);
  if (!(hsv_rate_hz >= 0 && std::isfinite(hsv_rate_hz))) {
    throw InvalidInput("displacement: hsv rate " + std::to_string(hsv_rate_hz) + " Hz must be >= 0");
  }
  if (hsv_width < 8 || hsv_height < 8 || hsv_width > 4096 || hsv_height > 4096) {
    throw InvalidInput("displacement: hsv size " + std::to_string(hsv_width) + "x" + std::to_string(hsv_height) +
                       " must be 8..4096 per side");
  }
  if (!(stale_after_s > 0)) throw InvalidInput("displacement: stale-after " + std::to_string(stale_after_s) + " s");
  if (pipeline.grid) pipeline.grid->validate();
  for (const auto& [name, p] : sensor_profiles) {
    if (std::find(sensors.begin(), sensors.end(), name) == sensors.end()) {
      throw InvalidInput("displacement: sensor profile given for '" + name + "', which is not a served sensor");
    }
    p.validate();
  }
  if (profile) profile->validate();
}

tracking::PipelineOptions DisplacementConfig::pipeline_for(const std::string& sensor) const {
  tracking::PipelineOptions o = pipeline;
  if (const auto it = sensor_profiles.find(sensor); it != sensor_profiles.end()) {
    o.profile = it->second;
  } else if (profile) {
    o.profile = profile;
  }
  return o;
}

struct DisplacementService::Sensor {
  std::string name;
  mutable std::mutex mutex;  // pipeline and counters
  tracking::Pipeline pipeline;
  tracking::FrameResult result;
  SensorCounters counters;
  std::atomic<int64_t> last_image_ns{0};
  int64_t last_hsv_ns = 0;
  std::unique_ptr<td::Publisher<tactile_msgs::msg::DisplacementField>> field_pub;
  std::unique_ptr<td::Publisher<sensor_msgs::msg::Image>> hsv_pub;
  std::unique_ptr<td::Subscriber<sensor_msgs::msg::Image>> image_sub;
  std::unique_ptr<td::DiagnosticsReporter> diag;
  bool stale = false;

  explicit Sensor(const tracking::PipelineOptions& o) : pipeline(o) {}
};

struct DisplacementService::CommandSub {
  td::Subscriber<tactile_msgs::msg::Command> sub;
  template <class F>
  CommandSub(td::Participant& p, F&& f) : sub(p, "command", td::qos(td::QosPreset::Reliable), std::forward<F>(f)) {}
};

namespace {
td::Level level_of(tracking::TrackingStatus s) {
  switch (s) {
    case tracking::TrackingStatus::Ok: return td::Level::Ok;
    case tracking::TrackingStatus::NoReference:
    case tracking::TrackingStatus::Covered:
    case tracking::TrackingStatus::Jump:
    case tracking::TrackingStatus::Implausible: return td::Level::Warn;
    case tracking::TrackingStatus::BadInput: return td::Level::Error;
  }
  return td::Level::Error;
}
}  // namespace

void DisplacementService::process_image(Sensor& sensor, const sensor_msgs::msg::Image& m, const cv::Mat& img,
                                        const std::string& bad, dds::Level& level, std::string& status) {
  auto& c = sensor.counters;
  ++c.frames;
  if (!bad.empty()) {
    ++c.bad_input;
    c.status = tracking::TrackingStatus::BadInput;
    level = td::Level::Error;
    status = "bad image: " + bad;
    return;
  }
  sensor.pipeline.process(img, sensor.result);
  const auto& st = sensor.result.stats;
  c.status = st.status;
  c.tracked = static_cast<uint32_t>(st.tracked);
  c.filled = static_cast<uint32_t>(st.filled);
  c.expected = static_cast<uint32_t>(st.expected);
  if (st.status == tracking::TrackingStatus::BadInput) ++c.bad_input;
  if (st.status == tracking::TrackingStatus::Covered) ++c.covered;
  if (st.status == tracking::TrackingStatus::Jump) ++c.jumps;
  if (st.status == tracking::TrackingStatus::Implausible) ++c.implausible;
  c.reference_markers = static_cast<uint32_t>(st.reference.markers);
  c.reference_coverage_permille = static_cast<uint32_t>(std::lround(1000.0 * st.reference.coverage));
  c.reference_poor = st.reference.poor;
  status = std::string(tracking::status_name(st.status));
  if (!st.message.empty()) status += ": " + st.message;
  level = level_of(st.status);
  if (st.status == tracking::TrackingStatus::BadInput || st.status == tracking::TrackingStatus::NoReference) {
    return;  // nothing measured
  }
  status += "; reference " + st.reference.summary();
  if (st.reference.poor && level == td::Level::Ok) level = td::Level::Warn;  // flagged, never silently used
  // A jump of the whole marker set between frames or a physically absurd field is reported, not published as a field.
  if (st.status == tracking::TrackingStatus::Jump || st.status == tracking::TrackingStatus::Implausible) return;
  td::FieldMeta meta;
  meta.sensor = sensor.name;
  meta.frame_id = m.header().frame_id();
  meta.stamp = td::from_msg(m.header().stamp());
  meta.frame_index = c.frames - 1;
  meta.markers_tracked = c.tracked;
  meta.markers_filled = c.filled;
  meta.markers_expected = c.expected;
  if (sensor.field_pub->publish(td::to_msg(sensor.result.field, meta))) {
    ++c.fields;
    const int64_t lat = to_nanoseconds(now_stamp()) - to_nanoseconds(meta.stamp);
    if (lat >= 0 && lat < 60'000'000'000LL) sensor.field_pub->stats().latency(lat);
  }
  const int64_t now = monotonic_ns();
  if (sensor.hsv_pub && now - sensor.last_hsv_ns >= static_cast<int64_t>(1e9 / config_.hsv_rate_hz)) {
    sensor.last_hsv_ns = now;
    tracking::HsvOptions ho;
    ho.max_magnitude = config_.hsv_max_px;
    ho.size = cv::Size(config_.hsv_width, config_.hsv_height);
    sensor.hsv_pub->publish(td::to_msg(tracking::field_to_hsv(sensor.result.field, ho), meta.stamp, meta.frame_id));
  }
}

DisplacementService::DisplacementService(td::Participant& participant, DisplacementConfig config)
    : config_((config.validate(), std::move(config))) {
  for (const auto& name : config_.sensors) {
    auto s = std::make_unique<Sensor>(config_.pipeline_for(name));
    s->name = name;
    Sensor* sp = s.get();
    s->field_pub = std::make_unique<td::Publisher<tactile_msgs::msg::DisplacementField>>(
        participant, td::sensor_topic(name, config_.output_leaf), td::qos(td::QosPreset::Sensor));
    if (config_.hsv_rate_hz > 0) {
      s->hsv_pub = std::make_unique<td::Publisher<sensor_msgs::msg::Image>>(
          participant, td::sensor_topic(name, config_.hsv_leaf), td::qos(td::QosPreset::Sensor));
    }
    std::vector<td::StreamStats*> outs = {&s->field_pub->stats()};
    if (s->hsv_pub) outs.push_back(&s->hsv_pub->stats());
    s->image_sub = std::make_unique<td::Subscriber<sensor_msgs::msg::Image>>(
        participant, td::sensor_topic(name, config_.input_leaf), td::qos(td::QosPreset::Sensor),
        [this, sp](const sensor_msgs::msg::Image& m, const td::ReceiveInfo&) {
          const int64_t now = monotonic_ns();
          sp->last_image_ns.store(now);
          cv::Mat img;
          std::string bad;
          try {
            img = td::view_image(m);
          } catch (const Error& e) {
            bad = e.what();
          }
          // The reporter calls the counters function under its own lock, which takes sp->mutex: set the
          // status only after releasing sp->mutex (one lock order).
          td::Level level = td::Level::Ok;
          std::string status;
          {
            std::lock_guard<std::mutex> lock(sp->mutex);
            process_image(*sp, m, img, bad, level, status);
          }
          sp->diag->set_status(level, status);
        },
        // Tracking takes milliseconds per frame: on the subscriber's own thread (one per sensor), never on the
        // receive thread that also reassembles the other sensors' images (docs/dds.md, "Image loss").
        td::Delivery::OwnThread);
    s->diag = std::make_unique<td::DiagnosticsReporter>(
        participant, "displacement", name, std::vector<td::StreamStats*>{&s->image_sub->stats()}, outs,
        config_.diagnostics_period);
    s->diag->set_status(td::Level::Warn, "waiting for images");
    s->diag->set_counters([sp] {
      std::lock_guard<std::mutex> lock(sp->mutex);
      const auto& c = sp->counters;
      return std::vector<std::pair<std::string, uint64_t>>{
          {"frames", c.frames},         {"fields", c.fields},   {"bad_input", c.bad_input},
          {"covered", c.covered},       {"jumps", c.jumps},     {"implausible", c.implausible},
          {"rereferences", c.rereferences},
          {"markers_tracked", c.tracked}, {"markers_filled", c.filled}, {"markers_expected", c.expected},
          {"reference_markers", c.reference_markers},
          {"reference_coverage_permille", c.reference_coverage_permille},
          {"reference_poor", c.reference_poor ? 1u : 0u}};
    });
    sensors_.push_back(std::move(s));
  }
  command_ = std::make_unique<CommandSub>(participant, [this](const tactile_msgs::msg::Command& m,
                                                              const td::ReceiveInfo&) {
    if (!m.target().empty() && m.target() != "displacement") return;
    if (m.verb() == "rereference") {
      request_reference(m.sensor());
    } else if (m.verb() != "") {
      spdlog::warn("displacement: unknown command verb '{}'", m.verb());
    }
  });
  watchdog_ = std::thread([this] { watchdog(); });
}

DisplacementService::~DisplacementService() {
  stop_ = true;
  if (watchdog_.joinable()) watchdog_.join();
  command_.reset();
  for (auto& s : sensors_) s->image_sub.reset();  // no callback after this
}

void DisplacementService::request_reference(const std::string& sensor) {
  for (auto& s : sensors_) {
    if (!sensor.empty() && sensor != s->name) continue;
    std::lock_guard<std::mutex> lock(s->mutex);
    s->pipeline.request_reference();
    ++s->counters.rereferences;
    spdlog::info("displacement: new reference for sensor '{}'", s->name);
  }
}

SensorCounters DisplacementService::counters(const std::string& sensor) const {
  for (const auto& s : sensors_) {
    if (s->name == sensor) {
      std::lock_guard<std::mutex> lock(s->mutex);
      return s->counters;
    }
  }
  throw InvalidInput("displacement: no sensor '" + sensor + "' in this service");
}

void DisplacementService::watchdog() {
  const auto stale_ns = static_cast<int64_t>(config_.stale_after_s * 1e9);
  const int64_t start = monotonic_ns();
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const int64_t now = monotonic_ns();
    for (auto& s : sensors_) {
      const int64_t last = s->last_image_ns.load();
      const bool stale = now - (last ? last : start) > stale_ns;
      if (stale && !s->stale) {
        s->diag->set_status(td::Level::Stale, "no image on " + td::sensor_topic(s->name, config_.input_leaf) +
                                                  " for more than " + std::to_string(config_.stale_after_s) + " s");
      }
      s->stale = stale;
    }
  }
}

}  // namespace tactile::services
