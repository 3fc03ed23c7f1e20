#include "tactile/services/orchestrator.hpp"

#include <chrono>
#include <cmath>

#include "tactile/core/error.hpp"
#include "tactile/core/parse.hpp"
#include "tactile/dds/convert.hpp"

namespace tactile::services {
namespace td = tactile::dds;
void OrchestratorConfig::validate() const {
  if (sensors.empty()) throw InvalidInput("orchestrator config: no sensors");
  for (const auto& s : sensors) td::check_sensor_name(s);
  controller.validate();
  if (!(std::isfinite(rate_hz) && rate_hz >= 1 && rate_hz <= 1000))
    throw InvalidInput("orchestrator config: rate_hz = " + std::to_string(rate_hz) + " must be in 1..1000");
  if (!(std::isfinite(perception_timeout_s) && perception_timeout_s > 0))
    throw InvalidInput("orchestrator config: perception_timeout_s = " + std::to_string(perception_timeout_s) +
                       " must be > 0");
  if (auto_start && controller.mode == grasp::GraspMode::OpenLoop && !open_loop_opening_mm)
    throw InvalidInput("orchestrator config: auto_start in open loop needs an opening (--opening)");
}

OrchestratorService::OrchestratorService(dds::Participant& participant, OrchestratorConfig config)
    : config_((config.validate(), std::move(config))),
      t0_ns_(monotonic_ns()),
      controller_(config_.controller),
      gripper_pub_(participant, "gripper/command", td::qos(td::QosPreset::Reliable)),
      arm_pub_(participant, "command", td::qos(td::QosPreset::Reliable)),
      state_pub_(participant, "orchestrator/state", td::qos(td::QosPreset::State)) {
  last_event_.resize(config_.sensors.size());
  for (size_t i = 0; i < config_.sensors.size(); ++i) {
    const auto& s = config_.sensors[i];
    event_subs_.push_back(std::make_unique<td::Subscriber<tactile_msgs::msg::ContactEvent>>(
        participant, td::sensor_topic(s, "events"), td::qos(td::QosPreset::Reliable),
        [this, i](const tactile_msgs::msg::ContactEvent& m, const td::ReceiveInfo&) {
          // (the DDS layer has already dropped events with a class id out of range)
          const double p = m.probabilities()[m.class_id()];
          const auto cls = static_cast<EventClass>(m.class_id());
          std::lock_guard<std::mutex> lock(mutex_);
          const double t = now_s();
          last_event_[i] = {t, cls};
          apply(controller_.on_event({m.sensor(), cls, p, t}));
        }));
    forecast_subs_.push_back(std::make_unique<td::Subscriber<tactile_msgs::msg::ContactForecast>>(
        participant, td::sensor_topic(s, "forecast"), td::qos(td::QosPreset::Reliable),
        [this](const tactile_msgs::msg::ContactForecast& m, const td::ReceiveInfo&) {
          grasp::ForecastInput f;
          f.sensor = m.sensor();
          for (size_t h = 0; h < m.class_ids().size(); ++h) {
            f.classes.push_back(static_cast<EventClass>(m.class_ids()[h]));
            const size_t k = 7 * h + m.class_ids()[h];
            f.confidence.push_back(k < m.probabilities().size() ? m.probabilities()[k] : 0.0);
          }
          std::lock_guard<std::mutex> lock(mutex_);
          f.time_s = now_s();
          apply(controller_.on_forecast(f));
        }));
  }
  gripper_sub_ = std::make_unique<td::Subscriber<tactile_msgs::msg::GripperState>>(
      participant, "gripper/state", td::qos(td::QosPreset::State),
      [this](const tactile_msgs::msg::GripperState& m, const td::ReceiveInfo&) {
        grasp::GripperReading r;
        r.status = static_cast<grasp::GripperStatus>(m.status());
        r.opening_mm = m.opening_m() * 1000.0;
        r.velocity_mmps = m.velocity_mps() * 1000.0;
        r.force_n = m.force_n();
        r.target_opening_mm = m.target_opening_m() * 1000.0;
        r.object_lift_mm = m.object_lift_m() * 1000.0;
        r.message = m.message();
        std::lock_guard<std::mutex> lock(mutex_);
        r.time_s = now_s();
        seen_gripper_ = true;
        apply(controller_.on_gripper(r));
      });
  control_sub_ = std::make_unique<td::Subscriber<tactile_msgs::msg::Command>>(
      participant, "command", td::qos(td::QosPreset::Reliable),
      [this](const tactile_msgs::msg::Command& m, const td::ReceiveInfo&) { on_control(m); });
  std::vector<td::StreamStats*> ins = {&gripper_sub_->stats(), &control_sub_->stats()};
  for (auto& s : event_subs_) ins.push_back(&s->stats());
  for (auto& s : forecast_subs_) ins.push_back(&s->stats());
  diag_ = std::make_unique<td::DiagnosticsReporter>(
      participant, "orchestrator", "", ins,
      std::vector<td::StreamStats*>{&gripper_pub_.stats(), &arm_pub_.stats(), &state_pub_.stats()});
  thread_ = std::thread([this] { loop(); });
}

OrchestratorService::~OrchestratorService() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  // Callbacks may still arrive until the subscribers are gone; they only lock mutex_ and touch members
  // declared before them, which outlive them.
}

double OrchestratorService::now_s() const { return static_cast<double>(monotonic_ns() - t0_ns_) * 1e-9; }

grasp::ControllerStatus OrchestratorService::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return controller_.status();
}

void OrchestratorService::start(std::optional<double> opening_mm) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!opening_mm && controller_.config().mode == grasp::GraspMode::OpenLoop) opening_mm = config_.open_loop_opening_mm;
  apply(controller_.start(now_s(), opening_mm));
  ++grasps_;
  started_once_ = true;
  spdlog::info("grasp {} started ({}, slip reaction {})", grasps_, grasp::mode_name(controller_.config().mode),
               grasp::reaction_name(controller_.config().reaction));
}

std::string OrchestratorService::perception_wait() const {
  // mutex_ held
  const auto& c = controller_.config();
  if (c.mode == grasp::GraspMode::OpenLoop && c.reaction == grasp::SlipReaction::None) return {};
  std::string missing;
  const double now = now_s();
  for (size_t i = 0; i < config_.sensors.size(); ++i) {
    const auto& e = last_event_[i];
    const bool live = e.time_s >= 0 && now - e.time_s <= config_.perception_timeout_s;
    if (live && e.cls == EventClass::Noncontact) continue;
    missing += (missing.empty() ? "" : ", ") + config_.sensors[i] +
               (live ? std::string(" (says ") + std::string(event_name(e.cls)) + ")" : std::string());
  }
  return missing.empty() ? std::string() : "waiting for noncontact events on tactile/<sensor>/events of " + missing;
}

void OrchestratorService::apply(const grasp::ControllerOutput& out) {
  // mutex_ held
  if (out.gripper) {
    const auto& c = *out.gripper;
    tactile_msgs::msg::GripperCommand m;
    m.header().stamp(td::to_msg(now_stamp()));
    m.header().frame_id("gripper");
    m.mode(static_cast<uint8_t>(c.mode));
    m.opening_m(static_cast<float>(c.opening_mm * 1e-3));
    m.speed_mps(static_cast<float>(c.speed_mmps * 1e-3));
    m.force_n(static_cast<float>(c.force_n));
    m.source("orchestrator");
    gripper_pub_.publish(m);
    spdlog::debug("gripper command: mode {} opening {:.2f} mm speed {:.0f} mm/s force {:.0f} N", static_cast<int>(c.mode),
                  c.opening_mm, c.speed_mmps, c.force_n);
  }
  if (out.arm) {
    tactile_msgs::msg::Command m;
    m.header().stamp(td::to_msg(now_stamp()));
    m.target("arm");
    m.verb("lift");
    m.argument(std::to_string(out.arm->height_mm));
    arm_pub_.publish(m);
  }
  const auto& st = controller_.status();
  const std::string s = std::string(grasp::phase_name(st.phase)) + ": " + st.reason;
  if (s != last_state_) {
    spdlog::info("{}", s);
    last_state_ = s;
    // Published by the loop thread (within a tick): a reliable keep-last-1 write from a DDS callback thread
    // can wait for acknowledgements that thread itself would have to process (seen: the orchestrator hung).
    state_dirty_ = true;
  }
}

void OrchestratorService::publish_state() {
  // mutex_ held
  const auto& st = controller_.status();
  tactile_msgs::msg::OrchestratorState m;
  m.header().stamp(td::to_msg(now_stamp()));
  m.header().frame_id("orchestrator");
  m.phase(static_cast<uint8_t>(st.phase));
  m.phase_name(grasp::phase_name(st.phase));
  m.reason(st.phase == grasp::Phase::Idle && !waiting_.empty() ? waiting_ : st.reason);
  m.mode(static_cast<uint8_t>(st.mode));
  m.reaction(static_cast<uint8_t>(st.reaction));
  m.grasps(static_cast<uint32_t>(grasps_));
  m.tightenings(static_cast<uint32_t>(st.tightenings));
  m.slip_events(static_cast<uint32_t>(st.slip_events));
  m.slip_forecasts(static_cast<uint32_t>(st.slip_forecasts));
  auto metres = [](double mm) { return std::isfinite(mm) ? static_cast<float>(mm * 1e-3) : 0.f; };
  m.target_opening_m(metres(st.target_opening_mm));
  m.force_limit_n(std::isfinite(st.force_limit_n) ? static_cast<float>(st.force_limit_n) : 0.f);
  m.contact_opening_m(metres(st.contact_opening_mm));
  state_pub_.publish(m);
}

void OrchestratorService::on_control(const tactile_msgs::msg::Command& m) {
  if (m.target() != "orchestrator") return;
  const auto args = words(m.argument());
  if (m.verb() == "grasp") {
    std::optional<double> opening;
    if (!args.empty()) opening = parse_number(args[0], "command grasp opening");
    start(opening);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (m.verb() == "release") {
    apply(controller_.release(now_s()));
  } else if (m.verb() == "reset") {
    controller_.reset();
    apply({});
  } else if (m.verb() == "mode" || m.verb() == "reaction") {
    if (args.size() != 1) throw InvalidInput("command " + m.verb() + ": argument '" + m.argument() + "' is not one word");
    auto cfg = controller_.config();
    if (m.verb() == "mode") cfg.mode = grasp::parse_mode(args[0]);
    else cfg.reaction = grasp::parse_reaction(args[0]);
    controller_ = grasp::GraspController(cfg);
    apply({});
    spdlog::info("{} set to {}", m.verb(), args[0]);
  } else {
    throw InvalidInput("command for orchestrator: unknown verb '" + m.verb() + "' (grasp, release, reset, mode, reaction)");
  }
}

void OrchestratorService::loop() {
  const auto period = std::chrono::duration<double>(1.0 / config_.rate_hz);
  auto next = std::chrono::steady_clock::now();
  int n = 0;
  while (!stop_) {
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    bool want_start = false;
    bool failed = false;
    std::string state;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      apply(controller_.tick(now_s()));
      want_start = config_.auto_start && seen_gripper_ && !started_once_;
      // Auto-start only on live perception that sees the untouched gel: closing blind (no reference yet,
      // classifier not running) would fail on the close timeout or, worse, squeeze on a stale field.
      const std::string wait = want_start ? perception_wait() : std::string();
      if (wait != waiting_) {
        if (!wait.empty()) spdlog::info("auto-start: {}", wait);
        waiting_ = wait;
        state_dirty_ = true;
      }
      if (!wait.empty()) want_start = false;
      if (++n % static_cast<int>(std::max(1.0, config_.rate_hz / 2)) == 0 || state_dirty_) {  // changes; ~2 Hz heartbeat
        publish_state();
        state_dirty_ = false;
      }
      failed = controller_.phase() == grasp::Phase::Failed;
      state = wait.empty() ? last_state_ : "idle: " + wait;
    }
    // Outside mutex_: the reporter's own lock is never taken while holding the service's (no lock cycle with
    // the DDS threads that call back into the service).
    diag_->set_status(failed ? td::Level::Error : td::Level::Ok, state);
    if (want_start) start();
    std::this_thread::sleep_until(next);
  }
}

}  // namespace tactile::services
