#include "tactile/services/camera.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>

#include <set>

#include "tactile/core/error.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/diagnostics.hpp"

namespace tactile::camera {

namespace {

namespace fdds = eprosima::fastdds::dds;

/// The image writer. Not tactile::dds::Publisher because as_fast_as_consumed needs the DataWriter's
/// wait_for_acknowledgments().
class ImageWriter {
 public:
  ImageWriter(dds::Participant& p, const std::string& topic, const dds::QosSpec& q)
      : core_(p.core()), topic_(topic) {
    auto* t = p.topic(topic, dds::type_support<sensor_msgs::msg::Image>());
    writer_ = core_->publisher->create_datawriter(t, dds::writer_qos(*core_->publisher, q), &listener_,
                                                  fdds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw dds::DdsError("cannot create a writer on '" + topic + "'");
  }
  ~ImageWriter() {
    std::lock_guard<std::mutex> lock(core_->mutex);
    core_->publisher->delete_datawriter(writer_);
  }
  bool publish(const sensor_msgs::msg::Image& m) {
    if (writer_->write(const_cast<sensor_msgs::msg::Image*>(&m))) {
      stats_.published();
      return true;
    }
    if (limiter_.allow()) spdlog::warn("write on '{}' failed", topic_);
    return false;
  }
  bool wait_for_acks(std::chrono::milliseconds timeout) {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout - s);
    return writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()), static_cast<uint32_t>(ns.count()))) ==
           ReturnCode_t::RETCODE_OK;
  }
  int matched() const { return listener_.matched.load(); }
  dds::StreamStats& stats() { return stats_; }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  struct Listener : fdds::DataWriterListener {
    std::atomic<int> matched{0};
    void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
      matched.store(s.current_count);
    }
  };
  std::shared_ptr<dds::ParticipantCore> core_;
  std::string topic_;
  Listener listener_;
  fdds::DataWriter* writer_ = nullptr;
  dds::StreamStats stats_;
  log::RateLimiter limiter_;
};

sim::ContactState from_msg(const tactile_msgs::msg::ContactState& m) {
  sim::ContactState s;
  s.stamp = dds::from_msg(m.header().stamp());
  s.sensor = m.sensor();
  s.in_contact = m.in_contact();
  s.center_x_mm = m.center_x_mm();
  s.center_y_mm = m.center_y_mm();
  s.radius_mm = m.radius_mm();
  s.normal_force_n = m.normal_force_n();
  s.shear_x_n = m.shear_x_n();
  s.shear_y_n = m.shear_y_n();
  s.torque_nm = m.torque_nm();
  s.slip_state = m.slip_state();
  s.slip_velocity_x_mmps = m.slip_velocity_x_mmps();
  s.slip_velocity_y_mmps = m.slip_velocity_y_mmps();
  s.slip_angular_velocity_radps = m.slip_angular_velocity_radps();
  s.event_class = m.event_class();
  s.object_name = m.object_name();
  s.object_shape = m.object_shape();
  s.object_hardness = m.object_hardness();
  s.friction = m.friction();
  return s;
}

}  // namespace

struct CameraService::Sensor {
  std::string name;
  std::string description;
  std::string frame_id;
  double rate_hz = 30;
  std::unique_ptr<ImageWriter> writer;
  std::unique_ptr<dds::Subscriber<tactile_msgs::msg::ContactState>> contact;
  std::unique_ptr<dds::DiagnosticsReporter> diag;
  std::unique_ptr<SourceRunner> runner;
  std::atomic<uint64_t> contact_messages{0};
  int64_t started_ns = 0;
  mutable std::mutex status_mutex;
  dds::Level level = dds::Level::Ok;
  std::string message = "starting";
};

CameraService::CameraService(dds::Participant& participant, std::vector<SensorSource> sensors, ServiceOptions options)
    : participant_(participant), options_(options) {
  if (sensors.empty()) throw InvalidInput("camera: no sensor to serve (give --sensor NAME=SOURCE or --config FILE)");
  std::set<std::string> names;
  for (auto& in : sensors) {
    dds::check_sensor_name(in.name);
    if (!names.insert(in.name).second) throw InvalidInput("camera: sensor '" + in.name + "' is given twice");
    if (!in.source) throw InvalidInput("camera: sensor '" + in.name + "' has no source");
  }
  for (auto& in : sensors) {
    auto s = std::make_unique<Sensor>();
    Sensor* sp = s.get();
    s->name = in.name;
    s->frame_id = in.name + "_optical";
    s->description = in.source->describe();
    const dds::QosSpec q = options_.as_fast_as_consumed ? dds::QosSpec{true, false, 1} : dds::qos(dds::QosPreset::Sensor);
    s->writer = std::make_unique<ImageWriter>(participant_, dds::sensor_topic(in.name, "image_raw"), q);
    std::vector<dds::StreamStats*> inputs;
    if (in.source->live()) {
      FrameSource* src = in.source.get();
      s->contact = std::make_unique<dds::Subscriber<tactile_msgs::msg::ContactState>>(
          participant_, dds::sensor_topic(in.name, "contact_state"), dds::qos(dds::QosPreset::Sensor),
          [src, sp](const tactile_msgs::msg::ContactState& m, const dds::ReceiveInfo&) {
            src->set_contact(from_msg(m));
            ++sp->contact_messages;
          });
      inputs.push_back(&s->contact->stats());
    }
    RunnerOptions ro;
    ro.rate_hz = options_.rate_hz;
    ro.as_fast_as_consumed = options_.as_fast_as_consumed;
    const bool fast = options_.as_fast_as_consumed;
    const auto ack_timeout = options_.ack_timeout;
    s->runner = std::make_unique<SourceRunner>(std::move(in.source), ro, [this, sp, fast, ack_timeout](CapturedFrame& f) {
      if (fast) {
        // Nothing is published before a reader is there to take it.
        while (sp->writer->matched() == 0 && !stop_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (stop_.load()) return false;
        f.stamp = now_stamp();
      }
      const auto msg = dds::to_msg(f.image, f.stamp, sp->frame_id);
      sp->writer->publish(msg);
      sp->writer->stats().latency(to_nanoseconds(now_stamp()) - to_nanoseconds(f.stamp));
      if (fast) sp->writer->wait_for_acks(ack_timeout);
      return true;
    });
    s->rate_hz = s->runner->rate_hz();
    s->diag = std::make_unique<dds::DiagnosticsReporter>(participant_, "camera", in.name, inputs,
                                                         std::vector<dds::StreamStats*>{&s->writer->stats()},
                                                         options_.diagnostics_period);
    s->diag->set_counters([sp] {
      const auto st = sp->runner->stats();
      std::vector<std::pair<std::string, uint64_t>> c{{"frames", st.frames},
                                                      {"dropped_frames", st.dropped},
                                                      {"late_frames", st.late},
                                                      {"source_failures", st.failures}};
      if (sp->contact) c.emplace_back("contact_states", sp->contact_messages.load());
      return c;
    });
    s->diag->set_status(dds::Level::Ok, "starting: " + s->description);
    sensors_.push_back(std::move(s));
  }
}

CameraService::~CameraService() { stop(); }

void CameraService::start() {
  stop_ = false;
  const int64_t now = monotonic_ns();
  for (auto& s : sensors_) {
    s->started_ns = now;
    s->runner->start();
    spdlog::info("sensor '{}': {} -> {} at {:.1f} Hz{}", s->name, s->description, dds::sensor_topic(s->name, "image_raw"),
                 s->rate_hz, options_.as_fast_as_consumed ? " (as fast as consumed)" : "");
  }
  if (!monitor_.joinable()) monitor_ = std::thread([this] { monitor(); });
}

void CameraService::stop() {
  stop_ = true;
  for (auto& s : sensors_) s->runner->stop();
  if (monitor_.joinable()) monitor_.join();
}

bool CameraService::finished() const {
  for (const auto& s : sensors_) {
    if (!s->runner->finished()) return false;
  }
  return true;
}

void CameraService::run() {
  while (!finished() && !wait_for_shutdown(std::chrono::milliseconds(100))) {
  }
}

void CameraService::monitor() {
  while (!stop_.load()) {
    const int64_t now = monotonic_ns();
    for (auto& s : sensors_) {
      const auto st = s->runner->stats();
      const int64_t stale_ns = std::max<int64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(options_.stale_after).count(),
          static_cast<int64_t>(5e9 / s->rate_hz));
      dds::Level level = dds::Level::Ok;
      std::string message;
      if (st.finished) {
        message = "finished: end of " + s->description;
      } else if (st.failed) {
        level = dds::Level::Error;
        message = "source failing (" + st.error + "), retrying";
      } else if (options_.as_fast_as_consumed && s->writer->matched() == 0) {
        message = "waiting for a reader of " + dds::sensor_topic(s->name, "image_raw");
      } else if (st.last_frame_ns == 0 ? now - s->started_ns > std::max<int64_t>(stale_ns, 5'000'000'000)
                                       : now - st.last_frame_ns > stale_ns) {
        // (a source may take a few seconds to deliver its first frame: a simulator builds its scene, a
        // camera starts streaming)
        level = dds::Level::Stale;
        message = st.last_frame_ns == 0 ? "no frame yet from " + s->description
                                        : "no frame for more than " + std::to_string(stale_ns / 1'000'000) +
                                              " ms from " + s->description;
      } else {
        message = "streaming " + s->description;
      }
      std::lock_guard<std::mutex> lock(s->status_mutex);
      if (level != s->level || message != s->message) {
        if (level != dds::Level::Ok) spdlog::warn("sensor '{}': {}", s->name, message);
        else if (s->level != dds::Level::Ok) spdlog::info("sensor '{}': recovered: {}", s->name, message);
        s->level = level;
        s->message = message;
        s->diag->set_status(level, message);
      }
    }
    for (int i = 0; i < 5 && !stop_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::vector<CameraService::SensorStatus> CameraService::status() const {
  std::vector<SensorStatus> out;
  for (const auto& s : sensors_) {
    SensorStatus st;
    st.name = s->name;
    st.source = s->description;
    st.stats = s->runner->stats();
    st.matched = s->writer->matched();
    std::lock_guard<std::mutex> lock(s->status_mutex);
    st.level = static_cast<int>(s->level);
    st.message = s->message;
    out.push_back(std::move(st));
  }
  return out;
}

std::vector<SensorSource> open_sensors(const std::vector<SensorSpec>& specs, const SourceDefaults& defaults) {
  std::vector<SensorSource> out;
  for (const auto& s : specs) out.push_back({s.name, open_source(s.source, defaults)});
  return out;
}

}  // namespace tactile::camera
