#pragma once
// The learned perception of the grasp experiments, in one process and in lock-step with the simulated
// gripper: per finger, the simulated FingerVision renders the contact state (tactile::sim), the displacement
// pipeline tracks its markers (tactile::tracking), and the shipped networks classify (LSTM) and forecast
// (PixelMotionNet + LSTM) on the same event window the classifier and predictor services keep
// (tactile::inference). The same libraries as the service processes, without DDS or wall-clock time, so a
// table of 200 trials takes minutes and is deterministic.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "tactile/grasp/events.hpp"
#include "tactile/inference/forecast.hpp"
#include "tactile/sim/simulator.hpp"
#include "tactile/tracking/pipeline.hpp"

namespace tactile::grasp_tool {

struct LearnedSourceOptions {
  std::filesystem::path classifier_model = "models/lstm.tnn";
  std::filesystem::path predictor_model = "models/pixelmotionnet.tnn";
  /// The simulated camera: 640x480 (the paper's sensor, what the shipped models were trained on) or 320x240,
  /// render preset clean, typical or worst.
  int width = 640;
  int height = 480;
  std::string preset = "typical";
  double camera_rate_hz = 30.0;
  /// A decision (and a forecast) every `every` fields, as the services (2: 15 Hz on a 30 Hz stream).
  int every = 2;
  /// Time from the newest frame to the decision reaching the orchestrator, s (camera exposure and transport,
  /// tracking, inference, DDS); the service processes measure about one frame.
  double latency_s = 1.0 / 30.0;
  /// Forecast horizons N_p (0: what the predictor was trained for).
  int horizons = 0;
  /// Scene seed of the cameras (background, lighting, markers); each trial's seed is mixed in.
  uint64_t scene_seed = 1;
  void validate() const;
};

class LearnedEventSource : public grasp::EventSource {
 public:
  /// Loads both models (IoError / InvalidInput naming the file). Throws InvalidInput for bad options.
  explicit LearnedEventSource(LearnedSourceOptions options);
  ~LearnedEventSource() override;

  std::string name() const override;
  bool is_stand_in() const override { return false; }
  void configure_trial(const grasp::ControllerConfig& config) override;
  void reset(uint64_t seed) override;
  void observe(const sim::ContactState& state, double t, std::vector<grasp::EventInput>& events,
               std::vector<grasp::ForecastInput>& forecasts) override;

  /// Frames rendered and tracked, decisions and forecasts made since construction (for reports and tests).
  struct Counters {
    uint64_t frames = 0, unmeasured = 0, decisions = 0, forecasts = 0;
  };
  const Counters& counters() const { return counters_; }

 private:
  struct Sensor;
  Sensor& sensor(const std::string& name);

  LearnedSourceOptions options_;
  std::shared_ptr<const nn::Classifier> classifier_;
  std::shared_ptr<const nn::Predictor> predictor_;
  std::unique_ptr<inference::Forecaster> forecaster_;
  std::string classifier_label_, predictor_label_;
  inference::WindowConfig classifier_window_, forecast_window_;
  bool perceive_ = true, forecast_ = true;
  uint64_t seed_ = 0;
  std::map<std::string, std::unique_ptr<Sensor>> sensors_;
  std::vector<std::pair<double, grasp::EventInput>> pending_events_;
  std::vector<std::pair<double, grasp::ForecastInput>> pending_forecasts_;
  Counters counters_;
};

}  // namespace tactile::grasp_tool
