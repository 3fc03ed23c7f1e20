// tactile-gripper: the gripper driver service (simulated Robotiq 2F-85 with FingerVision pads by default).
#include <CLI/CLI.hpp>

#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/services/gripper.hpp"
#include "tactile/services/robotiq.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-gripper", [&] {
    using namespace tactile;
    CLI::App app{"Gripper driver: executes gripper/command, publishes gripper/state; in simulation (the default driver) "
                 "also each finger's tactile/<sensor>/contact_state for the camera simulator."};
    services::GripperServiceConfig cfg;
    grasp::WorldParams world;
    std::string driver = "sim", object = "bottle";
    cli::ServiceOptions so;
    services::RobotiqOptions robotiq;
    int slave = robotiq.slave_id;
    app.add_option("--driver", driver, "Gripper driver: sim, or robotiq (a 2F-85 over Modbus RTU on --port)")
        ->check(CLI::IsMember({"sim", "robotiq"}));
    app.add_option("--port", robotiq.port, "robotiq: serial port (RS-485 adapter)");
    app.add_option("--baud", robotiq.baud, "robotiq: baud rate");
    app.add_option("--slave", slave, "robotiq: Modbus slave id")->check(CLI::Range(1, 247));
    app.add_option("--closed-count", robotiq.closed_count, "robotiq: POSITION count of closed fingers (calibration)");
    app.add_option("--newton-per-ma", robotiq.newton_per_ma, "robotiq: grip force per mA of motor current (calibration)");
    app.add_flag("--sim", [&](int64_t) { driver = "sim"; }, "Use the simulated gripper (the default)");
    app.add_option("--object", object, "Simulation: object between the fingers (box, ball, chess, yellow, bottle, cup, "
                                       "cone, rabbit, mouse, power or a tactile-sim object)");
    app.add_option("--rate", cfg.rate_hz, "gripper/state and driver update rate, Hz")->check(CLI::Range(1.0, 1000.0));
    app.add_option("--contact-rate", cfg.contact_rate_hz, "contact_state rate per finger, Hz");
    app.add_option("--time-scale", cfg.time_scale, "Simulation seconds per wall-clock second")->check(CLI::Range(0.01, 100.0));
    app.add_option("--left-sensor", world.left_sensor, "Sensor name of the left finger");
    app.add_option("--right-sensor", world.right_sensor, "Sensor name of the right finger");
    app.add_option("--pad-stiffness", world.gripper.pad_stiffness_n_per_mm, "Gel pad stiffness, N/mm")->check(CLI::PositiveNumber);
    app.add_flag("--truth-events", cfg.truth_events,
                 "Also publish ground-truth STAND-IN events/forecasts (model_name ground_truth_stand_in) for runs "
                 "without the perception services");
    app.add_option("--truth-latency", cfg.truth.latency_s, "Stand-in decision latency, s")->check(CLI::NonNegativeNumber);
    app.add_option("--weights-at", cfg.weight_times_s, "Scenario: add a weight at these times (s after start/reset)")
        ->delimiter(',');
    app.add_option("--weight-kg", cfg.weight_kg, "Scenario: mass of each weight, kg")->check(CLI::PositiveNumber);
    app.add_option("--weight-offset", cfg.weight_offset_mm, "Scenario: weight offset from the grasp axis, mm");
    cli::add_service_options(app, so);
    tactile::cli::parse(app, argc, argv);
    log::init("gripper", so.log_level);
    auto obj = grasp::find_grasp_object(object);
    if (!obj) throw InvalidInput("--object: unknown object '" + object + "'");
    install_shutdown_handlers();
    tactile::dds::ParticipantOptions po;
    po.name = "gripper";
    po.domain = so.domain_id();
    po.profile = so.profile;
    tactile::dds::Participant participant(po);
    std::unique_ptr<services::GripperDriver> drv;
    if (driver == "robotiq") {
      robotiq.slave_id = static_cast<uint8_t>(slave);
      drv = std::make_unique<services::RobotiqModbusDriver>(robotiq);
      spdlog::info("Robotiq 2F-85 on {} activated", robotiq.port);
    } else {
      drv = std::make_unique<services::SimGripperDriver>(world, *obj);
      spdlog::info("simulated gripper {} holding '{}' ({} mm, {} kg), sensors {} and {}", drv->name(), obj->name,
                   obj->width_mm, obj->mass_kg, world.left_sensor, world.right_sensor);
    }
    services::GripperService service(participant, cfg, std::move(drv));
    wait_for_shutdown();
    return 0;
  });
}
