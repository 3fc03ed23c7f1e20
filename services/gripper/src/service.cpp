#include "tactile/services/gripper.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/parse.hpp"
#include "tactile/dds/convert.hpp"

namespace tactile::services {
namespace td = tactile::dds;
namespace {

tactile_msgs::msg::ContactState to_msg(const sim::ContactState& s) {
  tactile_msgs::msg::ContactState m;
  m.header().stamp(td::to_msg(s.stamp));
  m.header().frame_id(s.sensor);
  m.sensor(s.sensor);
  m.in_contact(s.in_contact);
  m.center_x_mm(s.center_x_mm);
  m.center_y_mm(s.center_y_mm);
  m.radius_mm(s.radius_mm);
  m.normal_force_n(s.normal_force_n);
  m.shear_x_n(s.shear_x_n);
  m.shear_y_n(s.shear_y_n);
  m.torque_nm(s.torque_nm);
  m.slip_state(s.slip_state);
  m.slip_velocity_x_mmps(s.slip_velocity_x_mmps);
  m.slip_velocity_y_mmps(s.slip_velocity_y_mmps);
  m.slip_angular_velocity_radps(s.slip_angular_velocity_radps);
  m.event_class(s.event_class);
  m.object_name(s.object_name);
  m.object_shape(s.object_shape);
  m.object_hardness(s.object_hardness);
  m.friction(s.friction);
  return m;
}

constexpr const char* kStandInModel = "ground_truth_stand_in";

tactile_msgs::msg::ContactEvent event_msg(const grasp::EventInput& e, Stamp stamp, double window_s) {
  tactile_msgs::msg::ContactEvent m;
  m.header().stamp(td::to_msg(stamp));
  m.header().frame_id(e.sensor);
  m.sensor(e.sensor);
  m.class_id(static_cast<uint8_t>(e.cls));
  m.class_name(std::string(event_name(e.cls)));
  std::array<float, 7> p{};
  p[static_cast<int>(e.cls)] = 1.f;
  m.probabilities(p);
  m.window_start(td::to_msg(from_nanoseconds(to_nanoseconds(stamp) - static_cast<int64_t>(window_s * 1e9))));
  m.window_end(td::to_msg(stamp));
  m.model_name(kStandInModel);
  return m;
}

tactile_msgs::msg::ContactForecast forecast_msg(const grasp::ForecastInput& f, Stamp stamp, double step_s) {
  tactile_msgs::msg::ContactForecast m;
  m.header().stamp(td::to_msg(stamp));
  m.header().frame_id(f.sensor);
  m.sensor(f.sensor);
  m.horizons(static_cast<uint32_t>(f.classes.size()));
  for (size_t h = 0; h < f.classes.size(); ++h) {
    m.stamps().push_back(td::to_msg(from_nanoseconds(to_nanoseconds(stamp) + static_cast<int64_t>((h + 1) * step_s * 1e9))));
    m.class_ids().push_back(static_cast<uint8_t>(f.classes[h]));
    for (int c = 0; c < kNumEventClasses; ++c) m.probabilities().push_back(c == static_cast<int>(f.classes[h]) ? 1.f : 0.f);
  }
  m.model_name(kStandInModel);
  return m;
}

}  // namespace

void GripperServiceConfig::validate() const {
  auto bad = [](const std::string& w) { throw InvalidInput("gripper service config: " + w); };
  if (!(std::isfinite(rate_hz) && rate_hz >= 1 && rate_hz <= 1000)) bad("rate_hz = " + std::to_string(rate_hz) + " must be in 1..1000");
  if (!(std::isfinite(contact_rate_hz) && contact_rate_hz > 0 && contact_rate_hz <= rate_hz))
    bad("contact_rate_hz = " + std::to_string(contact_rate_hz) + " must be in (0, rate_hz]");
  if (!(std::isfinite(time_scale) && time_scale > 0 && time_scale <= 100)) bad("time_scale = " + std::to_string(time_scale) + " must be in (0, 100]");
  if (!(std::isfinite(weight_kg) && weight_kg > 0)) bad("weight_kg = " + std::to_string(weight_kg) + " must be > 0");
  for (double t : weight_times_s) {
    if (!(std::isfinite(t) && t >= 0)) bad("weight time " + std::to_string(t) + " s must be >= 0");
  }
  truth.validate();
}

GripperService::GripperService(dds::Participant& participant, GripperServiceConfig config,
                               std::unique_ptr<GripperDriver> driver)
    : participant_(participant),
      config_((config.validate(), std::move(config))),
      driver_(std::move(driver)),
      truth_(config_.truth),
      state_pub_(participant, "gripper/state", td::qos(td::QosPreset::State)),
      command_sub_(participant, "gripper/command", td::qos(td::QosPreset::Reliable),
                   [this](const auto& m, const td::ReceiveInfo&) { on_command(m); }),
      control_sub_(participant, "command", td::qos(td::QosPreset::Reliable),
                   [this](const auto& m, const td::ReceiveInfo&) { on_control(m); }) {
  if (!driver_) throw InvalidInput("gripper service: no driver");
  std::sort(config_.weight_times_s.begin(), config_.weight_times_s.end());
  for (const auto& s : driver_->contact_states({})) {
    td::check_sensor_name(s.sensor);
    sensors_.push_back(s.sensor);
    contact_pubs_.push_back(std::make_unique<td::Publisher<tactile_msgs::msg::ContactState>>(
        participant, td::sensor_topic(s.sensor, "contact_state"), td::qos(td::QosPreset::Sensor)));
    if (config_.truth_events) {
      event_pubs_.push_back(std::make_unique<td::Publisher<tactile_msgs::msg::ContactEvent>>(
          participant, td::sensor_topic(s.sensor, "events"), td::qos(td::QosPreset::Reliable)));
      forecast_pubs_.push_back(std::make_unique<td::Publisher<tactile_msgs::msg::ContactForecast>>(
          participant, td::sensor_topic(s.sensor, "forecast"), td::qos(td::QosPreset::Reliable)));
    }
  }
  if (config_.truth_events && sensors_.empty()) {
    throw InvalidInput("gripper service: --truth-events needs a simulated gripper (this driver has no contact states)");
  }
  std::vector<td::StreamStats*> outs = {&state_pub_.stats()};
  for (auto& p : contact_pubs_) outs.push_back(&p->stats());
  diag_ = std::make_unique<td::DiagnosticsReporter>(participant, "gripper", "",
                                                    std::vector<td::StreamStats*>{&command_sub_.stats(), &control_sub_.stats()},
                                                    outs);
  diag_->set_status(td::Level::Ok, driver_->name());
  diag_->set_counters([this] {
    return std::vector<std::pair<std::string, uint64_t>>{{"commands", commands_.load()}, {"commands_rejected", rejected_.load()}};
  });
  thread_ = std::thread([this] { loop(); });
}

GripperService::~GripperService() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void GripperService::on_command(const tactile_msgs::msg::GripperCommand& m) {
  grasp::GripperCommand c;
  c.mode = static_cast<grasp::GripperMode>(m.mode());
  c.opening_mm = m.opening_m() * 1000.0;
  c.speed_mmps = m.speed_mps() * 1000.0;
  c.force_n = m.force_n();
  c.source = m.source();
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    driver_->command(c);
    ++commands_;
  } catch (const InvalidInput& e) {
    ++rejected_;
    throw;  // counted and logged by the subscriber
  }
}

void GripperService::on_control(const tactile_msgs::msg::Command& m) {
  if (m.target() != "arm" && m.target() != "scenario" && m.target() != "gripper") return;
  const auto args = words(m.argument());
  std::lock_guard<std::mutex> lock(mutex_);
  bool handled = false;
  if (m.verb() == "lift") {
    if (args.size() != 1) throw InvalidInput("command lift: argument '" + m.argument() + "' is not one height in mm");
    handled = driver_->lift_to(parse_number(args[0], "command lift"));
  } else if (m.verb() == "add_weight") {
    if (args.empty() || args.size() > 2) throw InvalidInput("command add_weight: argument '" + m.argument() + "' is not '<kg> [offset_mm]'");
    handled = driver_->add_weight(parse_number(args[0], "command add_weight"),
                                  args.size() > 1 ? parse_number(args[1], "command add_weight offset") : 0.0);
  } else if (m.verb() == "reset") {
    handled = driver_->reset_scenario(args.empty() ? std::string() : args[0]);
    if (handled) {
      scenario_t_ = sim_t_;
      next_weight_ = 0;
      truth_.reset(0);
    }
  } else {
    throw InvalidInput("command for '" + m.target() + "': unknown verb '" + m.verb() + "' (lift, add_weight, reset)");
  }
  if (!handled) spdlog::warn("command {} {} ignored: the driver '{}' has no simulated arm/scenario", m.verb(), m.argument(), driver_->name());
  else spdlog::info("command {} {} {}", m.target(), m.verb(), m.argument());
}

void GripperService::publish_state(const grasp::GripperReading& r) {
  tactile_msgs::msg::GripperState m;
  m.header().stamp(td::to_msg(now_stamp()));
  m.header().frame_id("gripper");
  m.name(driver_->name());
  m.status(static_cast<uint8_t>(r.status));
  m.opening_m(static_cast<float>(r.opening_mm * 1e-3));
  m.velocity_mps(static_cast<float>(r.velocity_mmps * 1e-3));
  m.force_n(static_cast<float>(r.force_n));
  m.target_opening_m(static_cast<float>(r.target_opening_mm * 1e-3));
  m.object_lift_m(static_cast<float>(r.object_lift_mm * 1e-3));
  m.message(r.message);
  state_pub_.publish(m);
}

void GripperService::loop() {
  const auto period = std::chrono::duration<double>(1.0 / config_.rate_hz);
  auto next = std::chrono::steady_clock::now();
  const double dt = 1.0 / config_.rate_hz * config_.time_scale;
  std::vector<grasp::EventInput> events;
  std::vector<grasp::ForecastInput> forecasts;
  while (!stop_) {
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    grasp::GripperReading r;
    std::vector<sim::ContactState> contacts;
    events.clear();
    forecasts.clear();
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      driver_->update(dt);
      sim_t_ += dt;
      while (next_weight_ < config_.weight_times_s.size() && sim_t_ - scenario_t_ >= config_.weight_times_s[next_weight_]) {
        driver_->add_weight(config_.weight_kg, config_.weight_offset_mm);
        spdlog::info("scenario: weight {} of {} kg added", next_weight_ + 1, config_.weight_kg);
        ++next_weight_;
      }
      r = driver_->read();
      if (!sensors_.empty() && sim_t_ + 1e-9 >= next_contact_t_) {
        next_contact_t_ = sim_t_ + 1.0 / config_.contact_rate_hz * config_.time_scale;
        contacts = driver_->contact_states(now_stamp());
        if (config_.truth_events) {
          for (const auto& c : contacts) truth_.observe(c, sim_t_, events, forecasts);
        }
      }
    } catch (const Error& e) {
      diag_->set_status(td::Level::Error, e.what());
      spdlog::error("gripper driver: {}", e.what());
    }
    publish_state(r);
    for (size_t i = 0; i < contacts.size() && i < contact_pubs_.size(); ++i) contact_pubs_[i]->publish(to_msg(contacts[i]));
    const Stamp now = now_stamp();
    for (const auto& e : events) {
      for (size_t i = 0; i < sensors_.size(); ++i) {
        if (sensors_[i] == e.sensor) event_pubs_[i]->publish(event_msg(e, now, config_.truth.latency_s));
      }
    }
    for (const auto& f : forecasts) {
      for (size_t i = 0; i < sensors_.size(); ++i) {
        if (sensors_[i] == f.sensor) forecast_pubs_[i]->publish(forecast_msg(f, now, config_.truth.horizon_step_s));
      }
    }
    std::this_thread::sleep_until(next);
  }
}

}  // namespace tactile::services
