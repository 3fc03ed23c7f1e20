// tactile-predictor: predicted displacement fields and contact forecasts, per sensor (docs/inference.md).
#include <spdlog/spdlog.h>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/services/predictor.hpp"
#include "tactile/services/stream_options.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-predictor", [&] {
    CLI::App app{"Predict future displacement fields (PixelMotionNet) and forecast contact events: subscribes\n"
                 "tactile/<sensor>/displacement, publishes tactile/<sensor>/predicted (tactile_msgs/PredictedFields)\n"
                 "and tactile/<sensor>/forecast (tactile_msgs/ContactForecast). See docs/inference.md."};
    tactile::services::PredictorConfig c;
    tactile::services::StreamCli stream;
    tactile::cli::ServiceOptions so;
    std::string model = c.model.string(), classifier = c.classifier.string();
    bool no_forecast = false;
    tactile::services::add_stream_options(app, c, stream, "predict");
    app.add_option("-m,--model", model, "predictor model file")->capture_default_str();
    app.add_option("-c,--classifier", classifier, "classifier model file for the forecast")->capture_default_str();
    app.add_flag("--no-forecast", no_forecast, "publish predicted fields only (no classifier)");
    app.add_option("--model-name", c.model_name, "model_name of the predictions (default: <file stem>@<hash>)");
    app.add_option("--classifier-name", c.classifier_name, "classifier part of the forecast's model_name");
    app.add_option("-p,--horizons", c.horizons, "N_p, future fields to predict (0: what the model was trained for, else 5)")
        ->capture_default_str()->check(CLI::Range(0, 1000));
    app.add_option("--predicted", c.predicted_leaf, "predicted fields topic leaf")->capture_default_str();
    app.add_option("--forecast", c.forecast_leaf, "forecast topic leaf")->capture_default_str();
    tactile::cli::add_service_options(app, so);
    tactile::cli::parse(app, argc, argv);

    tactile::log::init("predictor", so.log_level);
    stream.apply(c);
    c.model = model;
    c.classifier = no_forecast ? std::filesystem::path() : std::filesystem::path(classifier);
    tactile::install_shutdown_handlers();
    tactile::dds::ParticipantOptions po{.name = "tactile-predictor", .domain = so.domain_id(), .profile = so.profile};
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
