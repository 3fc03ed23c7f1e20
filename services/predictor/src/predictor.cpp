#include "tactile/services/predictor.hpp"

#include <cstdio>

#include "adapter.hpp"
#include "tactile/core/error.hpp"
#include "tactile/inference/classify.hpp"

namespace tactile::services {

namespace {

using PredictedMsg = tactile_msgs::msg::PredictedFields;
using ForecastMsg = tactile_msgs::msg::ContactForecast;

class PredictorOutput final : public SensorOutput {
 public:
  PredictorOutput(dds::Participant& p, const std::string& sensor, const PredictorConfig& c,
                  std::shared_ptr<const inference::Forecaster> f, int64_t step_ns, std::string predicted_name,
                  std::string forecast_name)
      : forecaster_(std::move(f)), step_ns_(step_ns), predicted_name_(std::move(predicted_name)),
        forecast_name_(std::move(forecast_name)),
        predicted_(p, dds::sensor_topic(sensor, c.predicted_leaf), dds::qos(dds::QosPreset::Reliable)) {
    if (forecaster_->classifier() != nullptr)
      forecast_ = std::make_unique<dds::Publisher<ForecastMsg>>(p, dds::sensor_topic(sensor, c.forecast_leaf),
                                                                dds::qos(dds::QosPreset::Reliable));
  }

  void handle(const WindowJob& job, PipelineContext& ctx) override {
    const inference::ForecastResult r = forecaster_->run(job.window, step_ns_);
    ctx.forward.add(r.predict_ns + r.classify_ns);
    predicted_.publish(detail::to_predicted_msg(r, job.newest_stamp_ns, job.sensor, job.frame_id, predicted_name_));
    predicted_.stats().latency(job.latency_ns());
    if (forecast_) {
      forecast_->publish(detail::to_forecast_msg(r, job.newest_stamp_ns, job.sensor, job.frame_id, forecast_name_));
      forecast_->stats().latency(job.latency_ns());
      std::string line = "forecasting:";
      for (size_t h = 0; h < r.classes.size(); ++h) line += " " + std::string(event_name(r.classes[h]));
      ctx.health.activity(line);
    } else {
      ctx.health.activity("predicting " + std::to_string(r.predicted.size()) + " fields");
    }
  }
  std::vector<dds::StreamStats*> streams() override {
    std::vector<dds::StreamStats*> s{&predicted_.stats()};
    if (forecast_) s.push_back(&forecast_->stats());
    return s;
  }

 private:
  std::shared_ptr<const inference::Forecaster> forecaster_;
  int64_t step_ns_;
  std::string predicted_name_;
  std::string forecast_name_;
  dds::Publisher<PredictedMsg> predicted_;
  std::unique_ptr<dds::Publisher<ForecastMsg>> forecast_;
};

std::shared_ptr<const nn::Predictor> load_predictor(const std::filesystem::path& path) {
  return nn::load_predictor(inference::resolve_model_path(path, "predictor"));
}

std::shared_ptr<const nn::Classifier> load_classifier(const std::filesystem::path& path) {
  if (path.empty()) return nullptr;
  return nn::load_classifier(inference::resolve_model_path(path, "classifier"));
}

std::string label(const std::filesystem::path& file, const std::string& fallback) {
  if (file.empty()) return fallback;
  try {
    return inference::model_label(inference::resolve_model_path(file, "model"));
  } catch (const IoError&) {
    return fallback;  // models given in memory (tests) need not exist as files
  }
}

}  // namespace

PredictorService::PredictorService(dds::Participant& participant, PredictorConfig config)
    : PredictorService(participant, config, load_models(config)) {}

PredictorService::PredictorService(dds::Participant& participant, PredictorConfig config, Models models)
    : PredictorService(participant, std::move(config), std::move(models.first), std::move(models.second)) {}

PredictorService::Models PredictorService::load_models(const PredictorConfig& config) {
  // In this order, so a missing predictor is reported before a missing classifier.
  auto predictor = load_predictor(config.model);
  return {std::move(predictor), load_classifier(config.classifier)};
}

PredictorService::PredictorService(dds::Participant& participant, PredictorConfig config,
                                   std::shared_ptr<const nn::Predictor> predictor,
                                   std::shared_ptr<const nn::Classifier> classifier)
    : config_(std::move(config)) {
  if (!predictor) throw InvalidInput("predictor: no model");
  if (config_.horizons < 0 || config_.horizons > 1000)
    throw InvalidInput("predictor: horizons " + std::to_string(config_.horizons) + " must be in 0..1000 (0: the model's)");
  const int horizons = config_.horizons > 0 ? config_.horizons : inference::trained_horizons(predictor->spec());
  config_.horizons = horizons;
  if (config_.model_name.empty()) config_.model_name = label(config_.model, predictor->spec().arch);
  if (classifier && config_.classifier_name.empty())
    config_.classifier_name = label(config_.classifier, classifier->spec().arch);
  for (const auto* leaf : {&config_.predicted_leaf, &config_.forecast_leaf})
    if (leaf->empty()) throw InvalidInput("predictor: empty output topic leaf");
  forecaster_ = std::make_shared<const inference::Forecaster>(std::move(predictor), std::move(classifier), horizons);
  PipelineOptions o;
  o.process = "predictor";
  o.sensors = config_.sensors;
  o.input_leaf = config_.input_leaf;
  o.window = forecaster_->window_config(config_.window);
  o.every = config_.every;
  o.diagnostics_period = config_.diagnostics_period;
  o.stale_after_s = config_.stale_after_s;
  const int64_t step_ns = forecaster_->step_ns(o.window);
  const std::string forecast_name = config_.model_name + "+" + config_.classifier_name;
  pipeline_ = std::make_unique<SensorPipeline>(participant, o, [&](const std::string& sensor) {
    return std::make_unique<PredictorOutput>(participant, sensor, config_, forecaster_, step_ns, config_.model_name,
                                             forecast_name);
  });
}

PredictorService::~PredictorService() = default;

}  // namespace tactile::services
