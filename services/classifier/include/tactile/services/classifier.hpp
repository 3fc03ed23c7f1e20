#pragma once
// The classifier service (tactile-classifier): for each sensor, fields from tactile/<sensor>/displacement
// (tactile_msgs/DisplacementField, QoS sensor) go into a 1 s event window (tactile::inference::EventWindow);
// every `every`-th field the last N_in model-rate frames go through the classifier model (tactile::nn) and a
// tactile_msgs/ContactEvent is published on tactile/<sensor>/events (QoS reliable). Diagnostics per sensor on
// "diagnostics" (process "classifier"). See docs/inference.md.
//
//   tactile::dds::Participant p({.name = "classifier"});
//   tactile::services::ClassifierService service(p, {.sensors = {"left", "right"}, .model = "models/lstm.tnn"});
//   tactile::wait_for_shutdown();
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tactile/inference/window.hpp"
#include "tactile/nn/nn.hpp"
#include "tactile/services/sensor_pipeline.hpp"

namespace tactile::services {

/// Where the shipped classifier model lives, relative to the working directory (see docs/training.md).
inline constexpr const char* kDefaultClassifierModel = "models/lstm.tnn";

struct ClassifierConfig {
  std::vector<std::string> sensors = {"left"};
  std::filesystem::path model = kDefaultClassifierModel;
  /// ContactEvent.model_name; empty: inference::model_label(model) ("lstm@3f9a02c1").
  std::string model_name;
  /// Source rate, window length, max gap, tolerance; stride, N_in and grid come from the model file.
  inference::WindowConfig window;
  int every = 2;  ///< an event every `every` accepted fields (2: 15 Hz on a 30 Hz stream)
  std::string input_leaf = "displacement";
  std::string output_leaf = "events";
  std::chrono::milliseconds diagnostics_period{1000};
  double stale_after_s = 1.0;
};

class ClassifierService {
 public:
  /// Loads the model (IoError / InvalidInput naming the file), then subscribes. Throws InvalidInput for a bad
  /// config value, naming it.
  ClassifierService(dds::Participant& participant, ClassifierConfig config);
  /// The same with a model already loaded (tests, several services in one process).
  ClassifierService(dds::Participant& participant, ClassifierConfig config,
                    std::shared_ptr<const nn::Classifier> model);
  ~ClassifierService();

  const ClassifierConfig& config() const { return config_; }
  const nn::Classifier& model() const { return *model_; }
  /// The window config in use (the model's stride, N_in, grid).
  const inference::WindowConfig& window() const { return pipeline_->options().window; }
  SensorCounters counters(const std::string& sensor) const { return pipeline_->counters(sensor); }
  SensorPipeline& pipeline() { return *pipeline_; }

 private:
  ClassifierConfig config_;
  std::shared_ptr<const nn::Classifier> model_;
  std::unique_ptr<SensorPipeline> pipeline_;
};

}  // namespace tactile::services
