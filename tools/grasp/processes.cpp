#include "processes.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <map>
#include <sstream>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"

extern char** environ;

namespace tactile::grasp_tool {
namespace td = tactile::dds;
using namespace tactile::grasp;

void add_process_options(CLI::App& app, ProcessOptions& o) {
  app.add_option("--bin-dir", o.bin_dir, "Folder of the tactile-* programs (default: beside tactile-grasp)");
  app.add_option("--perception", o.perception,
                 "truth: the simulation's ground truth as events (a STAND-IN; without --in-process published by "
                 "tactile-gripper --truth-events); models: the learned path (simulated FingerVision images -> tracking "
                 "-> classifier + predictor; with --in-process the same libraries in this process, in lock-step, "
                 "else the tactile-camera sim-live, tactile-displacement, tactile-classifier, tactile-predictor processes)")
      ->check(CLI::IsMember({"truth", "models"}));
  app.add_option("--classifier-model", o.classifier_model, "--perception models: classifier model file (.tnn; default models/lstm.tnn)");
  app.add_option("--predictor-model", o.predictor_model, "--perception models: predictor model file (.tnn; default models/pixelmotionnet.tnn)");
  app.add_option("--log-dir", o.log_dir, "Without --in-process: folder for the processes' logs (default OUT/logs)");
}

namespace {

struct Child {
  std::string name;
  pid_t pid = -1;
};

std::string self_dir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

struct ProcessBackend::Impl {
  ProcessOptions o;
  std::vector<Child> children;
  std::unique_ptr<td::Participant> participant;
  std::unique_ptr<td::Publisher<tactile_msgs::msg::Command>> command_pub;
  std::unique_ptr<td::Subscriber<tactile_msgs::msg::GripperState>> gripper_sub;
  std::unique_ptr<td::Subscriber<tactile_msgs::msg::OrchestratorState>> orch_sub;
  std::vector<std::unique_ptr<td::Subscriber<tactile_msgs::msg::ContactEvent>>> event_subs;
  std::vector<std::unique_ptr<td::Subscriber<tactile_msgs::msg::ContactState>>> contact_subs;
  std::mutex mutex;
  // Latest values.
  bool have_gripper = false, have_orch = false;
  GripperReading gripper;
  Phase phase = Phase::Idle;
  std::string orch_message;
  tactile_msgs::msg::OrchestratorState orch;  ///< the latest orchestrator/state
  EventClass truth = EventClass::Noncontact;
  std::string source_model;
  /// Object mass plus the weights put on it (known to the tool, which adds them).
  double load_kg = 0.0;
  // Trial log.
  bool logging = false;
  int64_t t0 = 0;
  TrialResult* log = nullptr;

  double now() const { return static_cast<double>(monotonic_ns() - t0) * 1e-9; }

  void spawn(const std::string& program, std::vector<std::string> args) {
    const std::string path = o.bin_dir + "/" + program;
    if (access(path.c_str(), X_OK) != 0) throw IoError("cannot run '" + path + "' (build it, or pass --bin-dir)");
    args.insert(args.begin(), path);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string logfile = o.log_dir + "/" + program + "-" + std::to_string(children.size()) + ".log";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, logfile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, path.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw IoError("cannot start '" + path + "': " + std::strerror(rc));
    children.push_back({program, pid});
    std::string line;
    for (const auto& a : args) line += a + " ";
    spdlog::info("started {} (pid {}), log {}", line, pid, logfile);
  }

  void check_children() {
    for (const auto& c : children) {
      int st = 0;
      if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
        throw Error(c.name + " (pid " + std::to_string(c.pid) + ") ended early; see its log in " + o.log_dir);
      }
    }
  }

  void stop_children() {
    for (const auto& c : children) kill(c.pid, SIGTERM);
    for (const auto& c : children) {
      int st = 0;
      for (int i = 0; i < 50 && waitpid(c.pid, &st, WNOHANG) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (waitpid(c.pid, &st, WNOHANG) == 0) {
        kill(c.pid, SIGKILL);
        waitpid(c.pid, &st, 0);
      }
    }
    children.clear();
  }

  void send(const std::string& target, const std::string& verb, const std::string& argument = {}) {
    tactile_msgs::msg::Command m;
    m.header().stamp(td::to_msg(now_stamp()));
    m.target(target);
    m.verb(verb);
    m.argument(argument);
    command_pub->publish(m);
  }

  /// Waits until pred() (under the mutex) or the timeout; false on timeout.
  template <class F>
  bool wait(double seconds, F pred) {
    const int64_t end = monotonic_ns() + static_cast<int64_t>(seconds * 1e9);
    while (monotonic_ns() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (pred()) return true;
      }
      if (shutdown_requested()) throw Error("interrupted");
      check_children();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  void sample_locked() {
    if (!logging || log == nullptr) return;
    TrialSample s;
    s.t = now();
    s.opening_mm = gripper.opening_mm;
    s.target_mm = gripper.target_opening_mm;
    s.force_n = gripper.force_n;
    s.force_limit_n = orch.force_limit_n();
    s.lift_mm = gripper.object_lift_mm;
    s.load_kg = load_kg;
    s.phase = phase;
    s.truth = truth;
    log->log.push_back(s);
  }
};

ProcessBackend::ProcessBackend(ProcessOptions options, const grasp::ExperimentParams& params, const std::string& out_dir)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.o = options_;
  if (m.o.bin_dir.empty()) m.o.bin_dir = self_dir();
  if (m.o.log_dir.empty()) m.o.log_dir = out_dir + "/logs";
  std::filesystem::create_directories(m.o.log_dir);
  if (m.o.perception == "models" && (m.o.classifier_model.empty() || m.o.predictor_model.empty())) {
    throw InvalidInput("--perception models needs --classifier-model and --predictor-model");
  }
  const auto& c = params.controller;
  std::string sensors;
  for (const auto& s : m.o.sensors) sensors += (sensors.empty() ? "" : ",") + s;
  std::vector<std::string> gripper_args = {"--left-sensor", m.o.sensors.at(0), "--right-sensor", m.o.sensors.at(1),
                                           "--pad-stiffness", fmt(params.world.gripper.pad_stiffness_n_per_mm)};
  if (m.o.perception == "truth") {
    gripper_args.push_back("--truth-events");
    gripper_args.push_back("--truth-latency");
    gripper_args.push_back(fmt(m.o.truth_latency_s));
  }
  try {
    m.spawn("tactile-gripper", gripper_args);
    m.spawn("tactile-orchestrator",
            {"--sensors", sensors, "--close-speed", fmt(c.close_speed_mmps), "--close-force", fmt(c.close_force_n),
             "--squeeze", fmt(c.squeeze_mm), "--hold-force", fmt(c.hold_force_n), "--lift", fmt(c.lift_height_mm),
             "--lift-time", fmt(c.lift_time_s), "--hold-time", fmt(c.hold_time_s), "--tighten-step",
             fmt(c.tighten_step_mm), "--tighten-force-step", fmt(c.tighten_force_step_n), "--cooldown",
             fmt(c.tighten_cooldown_s), "--forecast-refractory", fmt(c.forecast_refractory_s), "--horizons", std::to_string(c.forecast_horizons), "--close-timeout",
             fmt(c.close_timeout_s), "--min-confidence", fmt(c.min_confidence)});
    if (m.o.perception == "models") {
      std::vector<std::string> cam;
      for (const auto& s : m.o.sensors) {
        cam.push_back("--sensor");
        cam.push_back(s + "=sim-live");
      }
      m.spawn("tactile-camera", cam);
      m.spawn("tactile-displacement", {"-s", sensors});
      m.spawn("tactile-classifier", {"-s", sensors, "-m", m.o.classifier_model});
      m.spawn("tactile-predictor", {"-s", sensors, "-m", m.o.predictor_model, "-c", m.o.classifier_model});
    }
    td::ParticipantOptions po;
    po.name = "tactile-grasp";
    m.participant = std::make_unique<td::Participant>(po);
    m.command_pub = std::make_unique<td::Publisher<tactile_msgs::msg::Command>>(*m.participant, "command",
                                                                                td::qos(td::QosPreset::Reliable));
    m.gripper_sub = std::make_unique<td::Subscriber<tactile_msgs::msg::GripperState>>(
        *m.participant, "gripper/state", td::qos(td::QosPreset::State),
        [&m](const tactile_msgs::msg::GripperState& s, const td::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(m.mutex);
          m.have_gripper = true;
          m.gripper.status = static_cast<GripperStatus>(s.status());
          m.gripper.opening_mm = s.opening_m() * 1e3;
          m.gripper.target_opening_mm = s.target_opening_m() * 1e3;
          m.gripper.force_n = s.force_n();
          m.gripper.object_lift_mm = s.object_lift_m() * 1e3;
          m.gripper.message = s.message();
          m.sample_locked();
        });
    m.orch_sub = std::make_unique<td::Subscriber<tactile_msgs::msg::OrchestratorState>>(
        *m.participant, "orchestrator/state", td::qos(td::QosPreset::State),
        [&m](const tactile_msgs::msg::OrchestratorState& d, const td::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(m.mutex);
          m.have_orch = true;
          m.orch_message = d.phase_name() + ": " + d.reason();
          if (m.logging && m.log && d.tightenings() > m.orch.tightenings()) m.log->tighten_times_s.push_back(m.now());
          m.orch = d;
          m.phase = static_cast<Phase>(d.phase());
        });
    for (const auto& s : m.o.sensors) {
      m.event_subs.push_back(std::make_unique<td::Subscriber<tactile_msgs::msg::ContactEvent>>(
          *m.participant, td::sensor_topic(s, "events"), td::qos(td::QosPreset::Reliable),
          [&m](const tactile_msgs::msg::ContactEvent& e, const td::ReceiveInfo&) {
            std::lock_guard<std::mutex> lock(m.mutex);
            m.source_model = e.model_name();
            if (m.logging && m.log) {
              m.log->events.push_back({e.sensor(), static_cast<EventClass>(e.class_id()), e.probabilities()[e.class_id()], m.now()});
            }
          }));
      m.contact_subs.push_back(std::make_unique<td::Subscriber<tactile_msgs::msg::ContactState>>(
          *m.participant, td::sensor_topic(s, "contact_state"), td::qos(td::QosPreset::Sensor),
          [&m](const tactile_msgs::msg::ContactState& cs, const td::ReceiveInfo&) {
            std::lock_guard<std::mutex> lock(m.mutex);
            if (is_event_id(cs.event_class())) m.truth = static_cast<EventClass>(cs.event_class());
          }));
    }
    if (!m.wait(30.0, [&m] { return m.have_gripper && m.have_orch && m.command_pub->matched() >= 2; })) {
      throw Error("the gripper and orchestrator processes did not appear on DDS within 30 s (logs in " + m.o.log_dir + ")");
    }
  } catch (...) {
    m.stop_children();
    throw;
  }
}

ProcessBackend::~ProcessBackend() {
  if (!impl_) return;
  impl_->gripper_sub.reset();
  impl_->orch_sub.reset();
  impl_->event_subs.clear();
  impl_->contact_subs.clear();
  impl_->stop_children();
}

std::string ProcessBackend::source_name() const {
  if (options_.perception == "truth") return "ground-truth stand-in published by tactile-gripper --truth-events";
  return "tactile-classifier (" + options_.classifier_model + ") + tactile-predictor (" + options_.predictor_model +
         ") on tactile-camera sim-live + tactile-displacement";
}

std::string ProcessBackend::describe() const { return "tactile-grasp --perception " + options_.perception + " (real processes over DDS)"; }

namespace {

/// Resets the scenario and the orchestrator, sets mode and reaction, and waits until the gel rests.
void prepare(ProcessBackend::Impl& m, const GraspObject& object, GraspMode mode, SlipReaction reaction) {
  const auto ready = [&] {
    return m.phase == Phase::Idle && m.gripper.opening_mm > 84.0 && m.gripper.object_lift_mm == 0.0 &&
           m.orch.mode() == static_cast<uint8_t>(mode) && m.orch.reaction() == static_cast<uint8_t>(reaction);
  };
  // The commands are idempotent: on a loaded machine a process may take long or miss one, so send them again.
  bool done = false;
  for (int attempt = 0; attempt < 3 && !done; ++attempt) {
    m.send("orchestrator", "reset");
    m.send("arm", "lift", "0");
    m.send("scenario", "reset", object.name);
    m.send("orchestrator", "mode", mode_name(mode));
    m.send("orchestrator", "reaction", reaction_name(reaction));
    done = m.wait(6.0, ready);
    if (!done) {
      std::lock_guard<std::mutex> lock(m.mutex);
      spdlog::warn("the processes did not reset within 6 s (orchestrator: {}); sending the reset again", m.orch_message);
    }
  }
  if (!done) {
    std::lock_guard<std::mutex> lock(m.mutex);
    throw Error("the processes did not reset for a trial on '" + object.name + "' (orchestrator: " + m.orch_message + ")");
  }
  // The displacement service keeps its reference and the classifier needs a full window at rest.
  std::this_thread::sleep_for(std::chrono::milliseconds(m.o.perception == "models" ? 1500 : 300));
}

void begin_log(ProcessBackend::Impl& m, TrialResult& r, bool keep) {
  std::lock_guard<std::mutex> lock(m.mutex);
  r.log.clear();
  r.events.clear();
  m.log = &r;
  m.logging = keep;
  m.t0 = monotonic_ns();
}

void end_log(ProcessBackend::Impl& m, TrialResult& r) {
  std::lock_guard<std::mutex> lock(m.mutex);
  m.logging = false;
  m.log = nullptr;
  r.tightenings = static_cast<int>(m.orch.tightenings());
  r.slip_events = static_cast<int>(m.orch.slip_events());
  r.slip_forecasts = static_cast<int>(m.orch.slip_forecasts());
  r.final_force_n = m.gripper.force_n;
  r.final_lift_mm = m.gripper.object_lift_mm;
  r.dropped = m.gripper.message == "object dropped";
  r.final_phase = m.phase;
  r.reason = m.orch_message;
}

}  // namespace

TrialResult ProcessBackend::contact_trial(const GraspObject& object, GraspMode mode, double noise_mm,
                                          const ExperimentParams& params, uint64_t) {
  auto& m = *impl_;
  TrialResult r;
  r.object = object.name;
  r.mode = mode;
  r.reaction = mode == GraspMode::OpenLoop ? SlipReaction::None : params.controller.reaction;
  r.opening_noise_mm = noise_mm;
  prepare(m, object, mode, r.reaction);
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.load_kg = object.mass_kg;
  }
  const double measured = object.width_mm + noise_mm;
  const double opening = mode == GraspMode::OpenLoop ? std::max(0.0, measured)
                                                     : std::clamp(measured + params.pre_grasp_margin_mm, 1.0, 85.0);
  begin_log(m, r, params.keep_log);
  uint32_t grasps = 0;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    grasps = m.orch.grasps();
  }
  for (int attempt = 0; attempt < 2; ++attempt) {  // a grasp command missed on a loaded machine is sent again
    m.send("orchestrator", "grasp", fmt(opening));
    if (m.wait(5.0, [&] { return m.orch.grasps() > grasps; })) break;
  }
  m.wait(60.0, [&] { return m.phase == Phase::Done || m.phase == Phase::Failed; });
  end_log(m, r);
  r.success = r.final_phase == Phase::Done && !r.dropped &&
              r.final_lift_mm >= params.lift_success_fraction * params.controller.lift_height_mm;
  m.send("orchestrator", "release");
  return r;
}

std::vector<ContactExperimentRow> ProcessBackend::contact_experiment(const std::vector<GraspObject>& objects, int trials,
                                                                     double sigma_mm, const ExperimentParams& params,
                                                                     uint64_t seed,
                                                                     const std::function<void(int, int)>& progress) {
  std::vector<ContactExperimentRow> rows;
  int done = 0;
  const int total = static_cast<int>(objects.size()) * trials;
  for (size_t i = 0; i < objects.size(); ++i) {
    ContactExperimentRow row;
    row.object = objects[i].name;
    row.trials = trials;
    for (int k = 0; k < trials; ++k) {
      const double noise = opening_noise(seed, static_cast<int>(i), k, sigma_mm);
      row.open_loop_success += contact_trial(objects[i], GraspMode::OpenLoop, noise, params, seed).success;
      row.closed_loop_success += contact_trial(objects[i], GraspMode::ClosedLoop, noise, params, seed).success;
      if (progress) progress(++done, total);
    }
    rows.push_back(row);
  }
  return rows;
}

TrialResult ProcessBackend::weights_trial(const GraspObject& object, SlipReaction reaction, const ExperimentParams& params,
                                          uint64_t) {
  auto& m = *impl_;
  TrialResult r;
  r.object = object.name;
  r.mode = GraspMode::OpenLoop;
  r.reaction = reaction;
  prepare(m, object, GraspMode::OpenLoop, reaction);
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.load_kg = object.mass_kg;
  }
  begin_log(m, r, params.keep_log);
  m.send("orchestrator", "grasp", fmt(std::max(0.0, object.width_mm - params.initial_squeeze_mm)));
  const bool held = m.wait(30.0, [&] { return m.phase == Phase::Holding || m.phase == Phase::Done; });
  int added = 0;
  if (held) {
    std::this_thread::sleep_for(std::chrono::duration<double>(params.first_weight_s));
    while (added < params.max_weights) {
      m.send("scenario", "add_weight", fmt(params.weight_kg) + " " + fmt(params.weight_offset_mm));
      ++added;
      {
        std::lock_guard<std::mutex> lock(m.mutex);
        m.load_kg += params.weight_kg;
      }
      if (m.wait(params.weight_interval_s, [&] { return m.gripper.message == "object dropped"; })) break;
    }
  }
  end_log(m, r);
  r.weights_added = added;
  r.success = held && !r.dropped;
  r.weights_held = !held ? 0 : (r.dropped ? std::max(0, added - 1) : added);
  m.send("orchestrator", "release");
  return r;
}

}  // namespace tactile::grasp_tool
