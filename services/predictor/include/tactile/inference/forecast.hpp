#pragma once
// The predictor step of the inference stage, the paper's cascade (Fig. 2 (a)) (no DDS): the predictor model
// (PixelMotionNet by default) reads the last N_in observed model-rate frames and rolls out N_p future frames,
// each prediction fed back as the next input; the classifier model then classifies, for each horizon h, the
// window of its N_in frames that ends in predicted frame h (observed frames followed by predictions 1..h).
// A slip class at horizon h is a slip predicted h model steps (h * stride / source rate) ahead.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/core/field.hpp"
#include "tactile/inference/window.hpp"
#include "tactile/nn/nn.hpp"

namespace tactile::inference {

struct ForecastResult {
  std::vector<Field> predicted;     ///< horizons 1..N_p
  std::vector<int64_t> stamps_ns;   ///< the time each predicted frame stands for
  /// Per horizon, when a classifier is used (else empty): class and softmax probabilities.
  std::vector<EventClass> classes;
  std::vector<std::array<float, kNumEventClasses>> probabilities;
  int64_t predict_ns = 0;   ///< forward time of the rollout
  int64_t classify_ns = 0;  ///< forward time of the N_p classifications
};

class Forecaster {
 public:
  /// classifier may be null (predicted fields only). horizons: N_p >= 1. Throws InvalidInput if the models
  /// disagree on stride or grid, or horizons is out of 1..1000.
  Forecaster(std::shared_ptr<const nn::Predictor> predictor, std::shared_ptr<const nn::Classifier> classifier,
             int horizons);

  int horizons() const { return horizons_; }
  /// Observed model-rate frames needed: max(predictor N_in, classifier N_in).
  int history_frames() const;
  /// Frames of the observation window: history_frames(), or 2 history_frames() - 1 at twice the model rate for
  /// a predictor that reads the frames half a model step back (nn::Predictor::reads_half_steps()).
  int window_frames() const;
  /// `base` with stride (the model's, halved for a half-step predictor), frames = window_frames() and grid of
  /// the models.
  WindowConfig window_config(WindowConfig base) const;
  /// Time between model-rate frames for a window of window_config(): the model's stride x the source period.
  int64_t step_ns(const WindowConfig& window) const;
  /// Runs the cascade on `observed` (at least window_frames() frames, sampled as window_config() says).
  /// step_ns: time between model-rate frames (the model's stride / source rate), for the stamps of the
  /// predictions.
  ForecastResult run(const Sampled& observed, int64_t step_ns) const;

  const nn::Predictor& predictor() const { return *predictor_; }
  const nn::Classifier* classifier() const { return classifier_.get(); }

 private:
  std::shared_ptr<const nn::Predictor> predictor_;
  std::shared_ptr<const nn::Classifier> classifier_;
  int horizons_;
};

/// N_p a predictor model was trained for (its "horizons" hyperparameter), or `fallback` if it has none.
int trained_horizons(const nn::ModelSpec& predictor, int fallback = 5);

}  // namespace tactile::inference
