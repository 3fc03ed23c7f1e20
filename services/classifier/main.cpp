// tactile-classifier: contact events from displacement fields, per sensor (docs/inference.md).
#include <spdlog/spdlog.h>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/services/classifier.hpp"
#include "tactile/services/stream_options.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile-classifier", [&] {
    CLI::App app{"Classify contact events: subscribes tactile/<sensor>/displacement, keeps a 1 s window per sensor,\n"
                 "feeds the last N_in stride-resampled frames to the classifier model and publishes\n"
                 "tactile/<sensor>/events (tactile_msgs/ContactEvent). See docs/inference.md."};
    tactile::services::ClassifierConfig c;
    tactile::services::StreamCli stream;
    tactile::cli::ServiceOptions so;
    std::string model = c.model.string();
    tactile::services::add_stream_options(app, c, stream, "publish an event");
    app.add_option("-m,--model", model, "classifier model file")->capture_default_str();
    app.add_option("--model-name", c.model_name, "model_name in the events (default: <file stem>@<hash of the file>)");
    app.add_option("--output", c.output_leaf, "output topic leaf: tactile/<sensor>/<leaf>")->capture_default_str();
    tactile::cli::add_service_options(app, so);
    tactile::cli::parse(app, argc, argv);

    tactile::log::init("classifier", so.log_level);
    stream.apply(c);
    c.model = model;
    tactile::install_shutdown_handlers();
    tactile::dds::ParticipantOptions po{.name = "tactile-classifier", .domain = so.domain_id(), .profile = so.profile};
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
