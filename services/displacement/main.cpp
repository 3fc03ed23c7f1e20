// tactile-displacement: camera images -> marker displacement fields, per sensor (docs/tracking.md).
#include <spdlog/spdlog.h>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/services/displacement.hpp"
#include "tactile/tracking/profile.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-displacement", [&] {
    CLI::App app{"Marker tracking: subscribes tactile/<sensor>/image_raw, publishes tactile/<sensor>/displacement\n"
                 "(tactile_msgs/DisplacementField) per frame and an HSV picture on tactile/<sensor>/displacement/hsv;\n"
                 "'rereference' on the command topic takes a new reference. See docs/tracking.md."};
    tactile::services::DisplacementConfig c;
    std::vector<std::string> sensors;
    tactile::cli::ServiceOptions so;
    int diag_ms = static_cast<int>(c.diagnostics_period.count());
    app.add_option("-s,--sensor", sensors, "sensor name(s) to serve; repeat or comma-separate (default left)")
        ->delimiter(',');
    app.add_option("--hsv-rate", c.hsv_rate_hz, "HSV pictures per second per sensor (0: none)")->capture_default_str();
    app.add_option("--hsv-max-px", c.hsv_max_px, "displacement at full HSV value, px (0: per picture)")
        ->capture_default_str();
    app.add_option("--reference-frames", c.pipeline.tracker.reference.frames, "frames the reference is taken over")
        ->capture_default_str()->check(CLI::Range(1, 1000));
    std::vector<std::string> profiles;
    app.add_option("--sensor-profile", profiles,
                   "sensor profile (YAML path or name, see tactile calibrate), for all sensors or as SENSOR=PROFILE; "
                   "repeat per sensor; 'auto' (the default) measures the markers on the sensor's first frames");
    app.add_option("--stale-after", c.stale_after_s, "Diagnostics STALE after this long without an image, s")
        ->capture_default_str();
    app.add_option("--diagnostics-period", diag_ms, "ms between Diagnostics reports")->capture_default_str()
        ->check(CLI::Range(10, 3600000));
    app.add_option("--input", c.input_leaf, "input topic leaf: tactile/<sensor>/<leaf>")->capture_default_str();
    app.add_option("--output", c.output_leaf, "output topic leaf")->capture_default_str();
    app.add_option("--hsv-output", c.hsv_leaf, "HSV picture topic leaf")->capture_default_str();
    tactile::cli::add_service_options(app, so);
    tactile::cli::parse(app, argc, argv);

    tactile::log::init("displacement", so.log_level);
    if (!sensors.empty()) c.sensors = sensors;
    for (const auto& p : profiles) {
      const auto eq = p.find('=');
      const std::string name = eq == std::string::npos ? p : p.substr(eq + 1);
      if (name == "auto") continue;
      if (eq == std::string::npos) {
        c.profile = tactile::tracking::load_profile(name);
      } else {
        c.sensor_profiles[p.substr(0, eq)] = tactile::tracking::load_profile(name);
      }
    }
    c.diagnostics_period = std::chrono::milliseconds(diag_ms);
    tactile::install_shutdown_handlers();
    tactile::dds::ParticipantOptions po;
    po.name = "tactile-displacement";
    po.profile = so.profile;
    po.domain = so.domain_id();
    tactile::dds::Participant participant(po);
    tactile::services::DisplacementService service(participant, c);
    std::string names;
    for (const auto& s : service.config().sensors) names += (names.empty() ? "" : ", ") + s;
    spdlog::info("sensors {}; HSV at {} Hz; domain {}", names, c.hsv_rate_hz, participant.domain());
    tactile::wait_for_shutdown();
    spdlog::info("shutting down");
    return 0;
  });
}
