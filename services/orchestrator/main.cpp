// tactile-orchestrator: the grasp orchestrator (paper Sec. 4.3) on DDS.
#include <CLI/CLI.hpp>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/services/orchestrator.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-orchestrator", [&] {
    using namespace tactile;
    CLI::App app{"Grasp orchestrator: closes until making_contact, squeezes, lifts, tightens on detected or predicted "
                 "slip. Start a grasp with --auto-start or: tactile pub command tactile_msgs/msg/Command "
                 "'{target: orchestrator, verb: grasp}' --once"};
    services::OrchestratorConfig cfg;
    auto& c = cfg.controller;
    std::string mode = "closed_loop", reaction = "predicted";
    cli::ServiceOptions so;
    double opening = -1;
    app.add_option("--sensors", cfg.sensors, "Sensors whose events/forecasts are used")->delimiter(',');
    app.add_option("--mode", mode, "closed_loop or open_loop");
    app.add_option("--reaction", reaction, "Slip reaction: none, detected or predicted");
    app.add_flag("--auto-start", cfg.auto_start,
                 "Start a grasp once the gripper is seen and every sensor's classifier reports noncontact");
    app.add_option("--perception-timeout", cfg.perception_timeout_s,
                   "Auto-start: an event older than this does not count as live perception, s");
    app.add_option("--opening", opening, "Open loop: target opening, mm");
    app.add_option("--pre-grasp", c.pre_grasp_opening_mm, "Closed loop: opening to start closing from, mm");
    app.add_option("--close-speed", c.close_speed_mmps, "Closing speed, mm/s");
    app.add_option("--close-force", c.close_force_n, "Force limit while closing, N");
    app.add_option("--squeeze", c.squeeze_mm, "Squeeze after contact, mm");
    app.add_option("--hold-force", c.hold_force_n, "Force limit after contact, N");
    app.add_option("--lift", c.lift_height_mm, "Lift height, mm");
    app.add_option("--lift-time", c.lift_time_s, "Time the lift takes, s");
    app.add_option("--hold-time", c.hold_time_s, "Time in HOLDING before DONE, s");
    app.add_option("--min-confidence", c.min_confidence, "Least probability of an event that is acted on");
    app.add_option("--contact-sensors", c.contact_sensors_required, "Sensors that must report making_contact");
    app.add_option("--tighten-step", c.tighten_step_mm, "Tightening step, mm");
    app.add_option("--tighten-force-step", c.tighten_force_step_n, "Force limit increase per tightening, N");
    app.add_option("--max-force", c.max_force_n, "Largest force limit, N");
    app.add_option("--cooldown", c.tighten_cooldown_s, "Least time between tightenings, s");
    app.add_option("--forecast-refractory", c.forecast_refractory_s,
                   "Slip forecasts within this long after a tightening are ignored (their history holds the "
                   "tightening), s; 0: off");
    app.add_option("--horizons", c.forecast_horizons, "Forecast horizons that count as predicted slip");
    app.add_option("--close-timeout", c.close_timeout_s, "Give up closing after this long without contact, s");
    cli::add_service_options(app, so);
    tactile::cli::parse(app, argc, argv);
    log::init("orchestrator", so.log_level);
    c.mode = grasp::parse_mode(mode);
    c.reaction = grasp::parse_reaction(reaction);
    if (opening >= 0) cfg.open_loop_opening_mm = opening;
    install_shutdown_handlers();
    tactile::dds::ParticipantOptions po;
    po.name = "orchestrator";
    po.domain = so.domain_id();
    po.profile = so.profile;
    tactile::dds::Participant participant(po);
    services::OrchestratorService service(participant, cfg);
    wait_for_shutdown();
    return 0;
  });
}
