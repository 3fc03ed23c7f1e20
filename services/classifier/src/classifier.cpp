#include "tactile/services/classifier.hpp"

#include <cstdio>

#include "adapter.hpp"
#include "tactile/core/error.hpp"
#include "tactile/inference/classify.hpp"

namespace tactile::services {

namespace {

using EventMsg = tactile_msgs::msg::ContactEvent;

class ClassifierOutput final : public SensorOutput {
 public:
  ClassifierOutput(dds::Participant& p, const std::string& sensor, const ClassifierConfig& c,
                   std::shared_ptr<const nn::Classifier> model, std::string model_name)
      : model_(std::move(model)), model_name_(std::move(model_name)),
        pub_(p, dds::sensor_topic(sensor, c.output_leaf), dds::qos(dds::QosPreset::Reliable)) {}

  void handle(const WindowJob& job, PipelineContext& ctx) override {
    const inference::Decision d = inference::classify(*model_, job.window);
    ctx.forward.add(d.forward_ns);
    pub_.publish(detail::to_event_msg(d, job.sensor, job.frame_id, model_name_));
    pub_.stats().latency(job.latency_ns());
    char buf[96];
    std::snprintf(buf, sizeof buf, "classifying: %s %.2f", std::string(event_name(d.event)).c_str(),
                  static_cast<double>(d.probabilities[static_cast<size_t>(d.event)]));
    ctx.health.activity(buf);
  }
  std::vector<dds::StreamStats*> streams() override { return {&pub_.stats()}; }

 private:
  std::shared_ptr<const nn::Classifier> model_;
  std::string model_name_;
  dds::Publisher<EventMsg> pub_;
};

std::shared_ptr<const nn::Classifier> load(const std::filesystem::path& path) {
  return nn::load_classifier(inference::resolve_model_path(path, "classifier"));
}

}  // namespace

ClassifierService::ClassifierService(dds::Participant& participant, ClassifierConfig config)
    : ClassifierService(participant, config, load(config.model)) {}

ClassifierService::ClassifierService(dds::Participant& participant, ClassifierConfig config,
                                     std::shared_ptr<const nn::Classifier> model)
    : config_(std::move(config)), model_(std::move(model)) {
  if (!model_) throw InvalidInput("classifier: no model");
  if (config_.output_leaf.empty()) throw InvalidInput("classifier: empty output topic leaf");
  if (config_.model_name.empty()) {
    std::filesystem::path file;
    try {
      file = inference::resolve_model_path(config_.model, "classifier");
    } catch (const IoError&) {
      // A model given in memory (tests) need not exist as a file.
    }
    config_.model_name = file.empty() ? model_->spec().arch : inference::model_label(file);
  }
  PipelineOptions o;
  o.process = "classifier";
  o.sensors = config_.sensors;
  o.input_leaf = config_.input_leaf;
  o.window = inference::window_for(model_->spec(), config_.window);
  o.every = config_.every;
  o.diagnostics_period = config_.diagnostics_period;
  o.stale_after_s = config_.stale_after_s;
  pipeline_ = std::make_unique<SensorPipeline>(participant, o, [&](const std::string& sensor) {
    return std::make_unique<ClassifierOutput>(participant, sensor, config_, model_, config_.model_name);
  });
}

ClassifierService::~ClassifierService() = default;

}  // namespace tactile::services
