#pragma once
// The predictor service (tactile-predictor): for each sensor, fields from tactile/<sensor>/displacement go into
// the same event window as the classifier's (tactile::inference::EventWindow); every `every`-th field the
// predictor model (PixelMotionNet by default) rolls out N_p future fields from the last N_in model-rate frames
// and publishes them on tactile/<sensor>/predicted (tactile_msgs/PredictedFields); with a classifier model it
// also classifies the windows that end in each predicted field and publishes tactile/<sensor>/forecast
// (tactile_msgs/ContactForecast: class and 7 probabilities per horizon) - the paper's slip prediction.
// Diagnostics per sensor (process "predictor"). See docs/inference.md.
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tactile/inference/forecast.hpp"
#include "tactile/services/sensor_pipeline.hpp"

namespace tactile::services {

inline constexpr const char* kDefaultPredictorModel = "models/pixelmotionnet.tnn";

struct PredictorConfig {
  std::vector<std::string> sensors = {"left"};
  std::filesystem::path model = kDefaultPredictorModel;
  /// Classifier for the forecast; empty: no forecast, predicted fields only.
  std::filesystem::path classifier = "models/lstm.tnn";
  std::string model_name;             ///< PredictedFields.model_name; empty: model_label(model)
  std::string classifier_name;        ///< part of ContactForecast.model_name; empty: model_label(classifier)
  int horizons = 0;                   ///< N_p; 0: what the predictor was trained for (else 5)
  inference::WindowConfig window;     ///< source rate, length, max gap, tolerance (the rest from the models)
  int every = 2;
  std::string input_leaf = "displacement";
  std::string predicted_leaf = "predicted";
  std::string forecast_leaf = "forecast";
  std::chrono::milliseconds diagnostics_period{1000};
  double stale_after_s = 1.0;
};

class PredictorService {
 public:
  /// Loads the models (IoError / InvalidInput naming the file), then subscribes.
  PredictorService(dds::Participant& participant, PredictorConfig config);
  /// The same with models already loaded (classifier may be null: no forecast).
  PredictorService(dds::Participant& participant, PredictorConfig config, std::shared_ptr<const nn::Predictor> predictor,
                   std::shared_ptr<const nn::Classifier> classifier);
  ~PredictorService();

  const PredictorConfig& config() const { return config_; }
  const inference::Forecaster& forecaster() const { return *forecaster_; }
  const inference::WindowConfig& window() const { return pipeline_->options().window; }
  SensorCounters counters(const std::string& sensor) const { return pipeline_->counters(sensor); }
  SensorPipeline& pipeline() { return *pipeline_; }

 private:
  using Models = std::pair<std::shared_ptr<const nn::Predictor>, std::shared_ptr<const nn::Classifier>>;
  PredictorService(dds::Participant& participant, PredictorConfig config, Models models);
  static Models load_models(const PredictorConfig& config);
  PredictorConfig config_;
  std::shared_ptr<const inference::Forecaster> forecaster_;
  std::unique_ptr<SensorPipeline> pipeline_;
};

}  // namespace tactile::services
