// tactile-classifier: contact events from displacement fields, per sensor (docs/inference.md).
#include <spdlog/spdlog.h>

#include <cstdio>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/services/classifier.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-classifier", [&] {
    CLI::App app{"Classify contact events: subscribes tactile/<sensor>/displacement, keeps a 1 s window per sensor,\n"
                 "feeds the last N_in stride-resampled frames to the classifier model and publishes\n"
                 "tactile/<sensor>/events (tactile_msgs/ContactEvent). See docs/inference.md."};
    tactile::services::ClassifierConfig c;
    std::vector<std::string> sensors;
    std::string model = c.model.string(), log_level, profile;
    int domain = -1;
    int diag_ms = static_cast<int>(c.diagnostics_period.count());
    app.add_option("-s,--sensor", sensors, "sensor name(s) to serve; repeat or comma-separate (default left)")
        ->delimiter(',');
    app.add_option("-m,--model", model, "classifier model file")->capture_default_str();
    app.add_option("--model-name", c.model_name, "model_name in the events (default: <file stem>@<hash of the file>)");
    app.add_option("--every", c.every, "publish an event every N accepted fields (2: 15 Hz on a 30 Hz stream)")
        ->capture_default_str()->check(CLI::Range(1, 1000));
    app.add_option("--input-rate", c.window.source_rate_hz, "nominal rate of the fields, Hz")->capture_default_str();
    app.add_option("--window", c.window.length_s, "history kept per sensor, s")->capture_default_str();
    app.add_option("--max-gap", c.window.max_gap_s, "a longer gap between fields restarts the window, s")
        ->capture_default_str();
    app.add_option("--tolerance", c.window.tolerance,
                   "a field within this fraction of a period of a sample time is used as is (else interpolated)")
        ->capture_default_str();
    app.add_option("--stale-after", c.stale_after_s, "Diagnostics STALE after this long without a field, s")
        ->capture_default_str();
    app.add_option("--diagnostics-period", diag_ms, "ms between Diagnostics reports")->capture_default_str()
        ->check(CLI::Range(10, 3600000));
    app.add_option("--input", c.input_leaf, "input topic leaf: tactile/<sensor>/<leaf>")->capture_default_str();
    app.add_option("--output", c.output_leaf, "output topic leaf: tactile/<sensor>/<leaf>")->capture_default_str();
    app.add_option("--profile", profile, "Fast DDS participant profile name (FASTRTPS_DEFAULT_PROFILES_FILE)");
    app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off (default: TACTILE_LOG_LEVEL or info)");
    tactile::cli::add_domain_option(app, domain);
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::printf("%s", app.help().c_str());
      return 0;
    }  // other parse errors: run_main prints them and exits 2

    tactile::log::init("classifier", log_level);
    if (!sensors.empty()) c.sensors = sensors;
    c.model = model;
    c.diagnostics_period = std::chrono::milliseconds(diag_ms);
    tactile::install_shutdown_handlers();
    tactile::dds::ParticipantOptions po{.name = "tactile-classifier", .domain = std::nullopt, .profile = profile};
    if (domain >= 0) po.domain = domain;
    tactile::dds::Participant participant(po);
    tactile::services::ClassifierService service(participant, c);
    const auto& w = service.window();
    std::string names;
    for (const auto& s : service.config().sensors) names += (names.empty() ? "" : ", ") + s;
    spdlog::info("model {} ({}, N_in {}, stride {}, grid {}x{}); sensors {}; an event every {} fields; domain {}",
                 service.config().model_name, service.model().spec().arch, w.frames, w.stride, w.rows, w.cols, names,
                 c.every, participant.domain());
    tactile::wait_for_shutdown();
    spdlog::info("shutting down");
    return 0;
  });
}
