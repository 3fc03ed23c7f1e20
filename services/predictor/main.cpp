// tactile-predictor: predicted displacement fields and contact forecasts, per sensor (docs/inference.md).
#include <spdlog/spdlog.h>

#include <cstdio>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/services/predictor.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-predictor", [&] {
    CLI::App app{"Predict future displacement fields (PixelMotionNet) and forecast contact events: subscribes\n"
                 "tactile/<sensor>/displacement, publishes tactile/<sensor>/predicted (tactile_msgs/PredictedFields)\n"
                 "and tactile/<sensor>/forecast (tactile_msgs/ContactForecast). See docs/inference.md."};
    tactile::services::PredictorConfig c;
    std::vector<std::string> sensors;
    std::string model = c.model.string(), classifier = c.classifier.string(), log_level, profile;
    bool no_forecast = false;
    int domain = -1;
    int diag_ms = static_cast<int>(c.diagnostics_period.count());
    app.add_option("-s,--sensor", sensors, "sensor name(s) to serve; repeat or comma-separate (default left)")
        ->delimiter(',');
    app.add_option("-m,--model", model, "predictor model file")->capture_default_str();
    app.add_option("-c,--classifier", classifier, "classifier model file for the forecast")->capture_default_str();
    app.add_flag("--no-forecast", no_forecast, "publish predicted fields only (no classifier)");
    app.add_option("--model-name", c.model_name, "model_name of the predictions (default: <file stem>@<hash>)");
    app.add_option("--classifier-name", c.classifier_name, "classifier part of the forecast's model_name");
    app.add_option("-p,--horizons", c.horizons, "N_p, future fields to predict (0: what the model was trained for, else 5)")
        ->capture_default_str()->check(CLI::Range(0, 1000));
    app.add_option("--every", c.every, "predict every N accepted fields (2: 15 Hz on a 30 Hz stream)")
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
    app.add_option("--predicted", c.predicted_leaf, "predicted fields topic leaf")->capture_default_str();
    app.add_option("--forecast", c.forecast_leaf, "forecast topic leaf")->capture_default_str();
    app.add_option("--profile", profile, "Fast DDS participant profile name (FASTRTPS_DEFAULT_PROFILES_FILE)");
    app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off (default: TACTILE_LOG_LEVEL or info)");
    tactile::cli::add_domain_option(app, domain);
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::printf("%s", app.help().c_str());
      return 0;
    }  // other parse errors: run_main prints them and exits 2

    tactile::log::init("predictor", log_level);
    if (!sensors.empty()) c.sensors = sensors;
    c.model = model;
    c.classifier = no_forecast ? std::filesystem::path() : std::filesystem::path(classifier);
    c.diagnostics_period = std::chrono::milliseconds(diag_ms);
    tactile::install_shutdown_handlers();
    tactile::dds::ParticipantOptions po{.name = "tactile-predictor", .domain = std::nullopt, .profile = profile};
    if (domain >= 0) po.domain = domain;
    tactile::dds::Participant participant(po);
    tactile::services::PredictorService service(participant, c);
    const auto& w = service.window();
    const auto& f = service.forecaster();
    std::string names;
    for (const auto& s : service.config().sensors) names += (names.empty() ? "" : ", ") + s;
    spdlog::info("predictor {} ({}, N_in {}), N_p {}, forecast {}; window {} frames at stride {}; sensors {}; domain {}",
                 service.config().model_name, f.predictor().spec().arch, f.predictor().input_frames(), f.horizons(),
                 f.classifier() ? service.config().classifier_name : std::string("off"), w.frames, w.stride, names,
                 participant.domain());
    tactile::wait_for_shutdown();
    spdlog::info("shutting down");
    return 0;
  });
}
