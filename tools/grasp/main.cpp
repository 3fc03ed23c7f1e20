// tactile-grasp: the paper's grasping experiments (Sec. 4.3, Table 3 and the weights experiment) on the
// simulated gripper, writing a Markdown report with the tables and plot PNGs.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "plot.hpp"
#include "learned_source.hpp"
#include "processes.hpp"
#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/progress.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/grasp/experiment.hpp"

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::grasp;
using namespace tactile::grasp_tool;

namespace {

struct Options {
  std::string out = "grasp-report";
  bool in_process = false;
  int trials = 10;
  double sigma_mm = 1.0;
  uint64_t seed = 1;
  std::vector<std::string> objects;
  std::string weights_object = "bottle";
  double latency_s = 0.3;
  bool run_contact = true;
  bool run_weights = true;
  ExperimentParams params;
  ProcessOptions proc;
  LearnedSourceOptions learned;
  std::string camera = "640x480";
};

std::vector<GraspObject> pick_objects(const std::vector<std::string>& names) {
  if (names.empty()) return grasp_objects();
  std::vector<GraspObject> v;
  for (const auto& n : names) {
    auto o = find_grasp_object(n);
    if (!o) throw InvalidInput("--objects: unknown object '" + n + "' (known: box, ball, chess, yellow, bottle, cup, cone, rabbit, mouse, power, or a tactile-sim object)");
    v.push_back(*o);
  }
  return v;
}

std::string pct(int k, int n) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << (n > 0 ? 100.0 * k / n : 0.0) << " %";
  return s.str();
}

int run(const Options& o) {
  fs::create_directories(o.out);
  auto objects = pick_objects(o.objects);
  const auto weights_obj = find_grasp_object(o.weights_object);
  if (!weights_obj) throw InvalidInput("--weights-object: unknown object '" + o.weights_object + "'");
  TruthSourceParams tp;
  tp.latency_s = o.latency_s;
  GroundTruthEventSource truth(tp);
  std::unique_ptr<LearnedEventSource> learned;
  std::unique_ptr<ExperimentBackend> backend;
  if (o.in_process && o.proc.perception == "models") {
    LearnedSourceOptions lo = o.learned;
    if (!o.proc.classifier_model.empty()) lo.classifier_model = o.proc.classifier_model;
    if (!o.proc.predictor_model.empty()) lo.predictor_model = o.proc.predictor_model;
    lo.width = o.camera == "320x240" ? 320 : 640;
    lo.height = o.camera == "320x240" ? 240 : 480;
    lo.camera_rate_hz = o.params.camera_rate_hz;
    learned = std::make_unique<LearnedEventSource>(lo);
    backend = std::make_unique<InProcessBackend>(*learned, "tactile-grasp --in-process --perception models --camera " + o.camera + " --camera-preset " + lo.preset);
  } else if (o.in_process) {
    backend = std::make_unique<InProcessBackend>(truth, "tactile-grasp --in-process");
  } else {
    ProcessOptions po = o.proc;
    po.truth_latency_s = o.latency_s;
    backend = std::make_unique<ProcessBackend>(po, o.params, o.out);
  }

  std::ostringstream md;
  md << "# Grasping experiments (paper Sec. 4.3)\n\n";
  md << "Event source: **" << backend->source_name() << "**";
  if (backend->stand_in()) {
    md << ".\n\n> **STAND-IN RESULTS.** The contact events and slip forecasts below come from the simulation's ground\n"
          "> truth (ContactState.event_class delayed by " << o.latency_s << " s, and an extrapolation of the friction\n"
          "> utilisation for forecasts), not from the learned classifier and predictor. They test the gripper model and\n"
          "> the orchestrator; they are **not** the paper's result.\n\n";
  } else {
    md << ".\n\n";
  }
  md << "Run: `" << backend->describe() << "`, seed " << o.seed << ".\n\n";
  const auto& g = o.params.world.gripper;
  md << "Gripper model: " << g.name << ", opening 0.." << g.max_opening_mm << " mm, speed " << g.min_speed_mmps << ".."
     << g.max_speed_mmps << " mm/s, force " << g.min_force_n << ".." << g.max_force_n << " N, pad stiffness "
     << g.pad_stiffness_n_per_mm << " N/mm. Controller: closing " << o.params.controller.close_speed_mmps
     << " mm/s with a " << o.params.controller.close_force_n << " N limit, squeeze " << o.params.controller.squeeze_mm
     << " mm at " << o.params.controller.hold_force_n << " N, lift " << o.params.controller.lift_height_mm
     << " mm; tighten " << o.params.controller.tighten_step_mm << " mm / +" << o.params.controller.tighten_force_step_n
     << " N per slip, cooldown " << o.params.controller.tighten_cooldown_s << " s.\n\n";

  if (o.run_contact) {
    const int n = static_cast<int>(objects.size()) * o.trials;
    ProgressBar bar("contact experiment", static_cast<uint64_t>(n));
    auto rows = backend->contact_experiment(objects, o.trials, o.sigma_mm, o.params, o.seed, [&](int, int) { bar.tick(); });
    bar.finish();
    md << "## Contact detection (Table 3)\n\n" << objects.size() << " objects x " << o.trials
       << " trials; target opening = measured opening (the object's width) + N(0, " << o.sigma_mm
       << " mm^2). Open loop closes to it and lifts; closed loop closes from it + "
       << o.params.pre_grasp_margin_mm << " mm until `making_contact`, squeezes, lifts. Success: the object is "
       << o.params.lift_success_fraction * 100 << " % of the lift height up after holding "
       << o.params.controller.hold_time_s << " s.\n\n| Detection |";
    for (const auto& r : rows) md << " " << r.object << " |";
    md << " Average |\n|---|";
    for (size_t i = 0; i <= rows.size(); ++i) md << "---|";
    int so = 0, sc = 0, tot = 0;
    md << "\n| Without (open loop) |";
    for (const auto& r : rows) { md << " " << r.open_loop_success << " |"; so += r.open_loop_success; tot += r.trials; }
    md << " " << pct(so, tot) << " |\n| With (closed loop) |";
    for (const auto& r : rows) { md << " " << r.closed_loop_success << " |"; sc += r.closed_loop_success; }
    md << " **" << pct(sc, tot) << "** |\n\nPaper (real robot, learned classifier): 46 % without, 98 % with.\n\n";
    std::cout << "contact experiment: open loop " << pct(so, tot) << ", closed loop " << pct(sc, tot) << "\n";
    // One closed-loop and one open-loop trial, plotted.
    ExperimentParams lp = o.params;
    lp.keep_log = true;
    const double noise = opening_noise(o.seed, 0, 0, o.sigma_mm);
    auto closed = backend->contact_trial(objects.front(), GraspMode::ClosedLoop, noise, lp, o.seed);
    auto open = backend->contact_trial(objects.front(), GraspMode::OpenLoop, noise, lp, o.seed);
    if (!closed.log.empty()) {
      plot_trial(closed, "closed loop, " + closed.object + ", opening noise " + std::to_string(noise) + " mm: " +
                             (closed.success ? "lifted" : "failed"), o.out + "/contact_closed_loop.png");
      plot_trial(open, "open loop, " + open.object + ", opening noise " + std::to_string(noise) + " mm: " +
                           (open.success ? "lifted" : "failed"), o.out + "/contact_open_loop.png");
      md << "![closed loop trial](contact_closed_loop.png)\n\n![open loop trial](contact_open_loop.png)\n\n";
    }
  }
  if (o.run_weights) {
    ExperimentParams lp = o.params;
    lp.keep_log = true;
    md << "## Weights (stable grasp under slippage)\n\nObject `" << weights_obj->name << "` (" << weights_obj->mass_kg
       << " kg, friction " << weights_obj->props.friction << "), held at opening width - " << o.params.initial_squeeze_mm
       << " mm; weights of " << o.params.weight_kg << " kg added every " << o.params.weight_interval_s
       << " s (each loads over " << o.params.world.weight_ramp_s << " s), at most " << o.params.max_weights
       << ".\n\n| Slip reaction | weights held | dropped | tightenings | slip events | slip forecasts | final force [N] |\n"
          "|---|---|---|---|---|---|---|\n";
    for (auto r : {SlipReaction::None, SlipReaction::Detected, SlipReaction::Predicted}) {
      auto res = backend->weights_trial(*weights_obj, r, lp, o.seed);
      md << "| " << reaction_name(r) << " | " << res.weights_held << " of " << res.weights_added << " | "
         << (res.dropped ? "yes" : "no") << " | " << res.tightenings << " | " << res.slip_events << " | "
         << res.slip_forecasts << " | " << std::fixed << std::setprecision(1) << res.final_force_n << " |\n";
      std::cout << "weights, reaction " << reaction_name(r) << ": " << res.weights_held << " held of "
                << res.weights_added << (res.dropped ? " (dropped)" : "") << "\n";
      if (!res.log.empty()) {
        const std::string png = std::string("weights_") + reaction_name(r) + ".png";
        plot_trial(res, std::string("weights, slip reaction ") + reaction_name(r) + ": " + std::to_string(res.weights_held) +
                            " weights held", o.out + "/" + png);
        md.unsetf(std::ios::fixed);
        md << std::setprecision(6);
      }
    }
    md << "\nPaper (real robot): 3 weights held without slip prediction, 7 with.\n\n";
    for (auto r : {"none", "detected", "predicted"}) md << "![weights, " << r << "](weights_" << r << ".png)\n\n";
  }
  std::ofstream f(o.out + "/report.md");
  f << md.str();
  if (!f) throw IoError("cannot write '" + o.out + "/report.md'");
  std::cout << "report: " << o.out << "/report.md\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile-grasp", [&] {
    Options o;
    CLI::App app{"The paper's grasping experiments on the simulated gripper: contact detection (open vs closed loop, "
                 "Table 3) and weights (without/with slip reaction). Writes OUT/report.md and plots."};
    std::string what = "all";
    app.add_option("experiment", what, "contact, weights or all")->check(CLI::IsMember({"contact", "weights", "all"}));
    app.add_option("-o,--out", o.out, "Output folder for report.md and the PNGs");
    app.add_flag("--in-process", o.in_process,
                 "Run the libraries in this process (fast) instead of the real service processes");
    app.add_option("--trials", o.trials, "Trials per object")->check(CLI::Range(1, 1000));
    app.add_option("--sigma", o.sigma_mm, "Opening noise standard deviation, mm")->check(CLI::NonNegativeNumber);
    app.add_option("--seed", o.seed, "Seed of the opening noise");
    app.add_option("--objects", o.objects, "Objects of the contact experiment (default: the 10 of Table 3)")->delimiter(',');
    app.add_option("--weights-object", o.weights_object, "Object of the weights experiment");
    app.add_option("--weight-kg", o.params.weight_kg, "Mass of one weight")->check(CLI::PositiveNumber);
    app.add_option("--max-weights", o.params.max_weights, "Most weights added")->check(CLI::Range(1, 100));
    app.add_option("--weight-interval", o.params.weight_interval_s, "Seconds between weights")->check(CLI::PositiveNumber);
    app.add_option("--initial-squeeze", o.params.initial_squeeze_mm, "Weights experiment: opening = width - this, mm");
    app.add_option("--latency", o.latency_s, "Ground-truth stand-in: latency of its decisions, s")->check(CLI::NonNegativeNumber);
    app.add_option("--squeeze", o.params.controller.squeeze_mm, "Closed loop: squeeze after contact, mm");
    app.add_option("--close-speed", o.params.controller.close_speed_mmps, "Closed loop: closing speed, mm/s");
    add_process_options(app, o.proc);
    app.add_option("--camera", o.camera, "--in-process --perception models: simulated camera size")
        ->check(CLI::IsMember({"640x480", "320x240"}))->capture_default_str();
    app.add_option("--camera-preset", o.learned.preset, "--in-process --perception models: render preset")
        ->check(CLI::IsMember({"clean", "typical", "worst"}))->capture_default_str();
    app.add_option("--perception-latency", o.learned.latency_s,
                   "--in-process --perception models: time from a frame to its decision at the orchestrator, s")
        ->check(CLI::NonNegativeNumber)->capture_default_str();
    tactile::cli::parse(app, argc, argv);
    log::init("tactile-grasp");
    install_shutdown_handlers();
    o.run_contact = what != "weights";
    o.run_weights = what != "contact";
    o.params.validate();
    return run(o);
  });
}
