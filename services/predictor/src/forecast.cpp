#include "tactile/inference/forecast.hpp"

#include <algorithm>

#include "tactile/core/error.hpp"
#include "tactile/core/time.hpp"

namespace tactile::inference {

Forecaster::Forecaster(std::shared_ptr<const nn::Predictor> predictor, std::shared_ptr<const nn::Classifier> classifier,
                       int horizons)
    : predictor_(std::move(predictor)), classifier_(std::move(classifier)), horizons_(horizons) {
  if (!predictor_) throw InvalidInput("forecast: no predictor model");
  if (horizons_ < 1 || horizons_ > 1000)
    throw InvalidInput("forecast: horizons " + std::to_string(horizons_) + " must be in 1..1000");
  if (classifier_) {
    const auto& p = predictor_->spec().input;
    const auto& c = classifier_->spec().input;
    if (p.stride != c.stride)
      throw InvalidInput("forecast: predictor '" + predictor_->spec().arch + "' runs at stride " +
                         std::to_string(p.stride) + ", classifier '" + classifier_->spec().arch + "' at stride " +
                         std::to_string(c.stride) + ": their frames would not line up");
    if (p.rows != c.rows || p.cols != c.cols)
      throw InvalidInput("forecast: predictor grid " + std::to_string(p.rows) + "x" + std::to_string(p.cols) +
                         " differs from classifier grid " + std::to_string(c.rows) + "x" + std::to_string(c.cols));
  }
}

int Forecaster::history_frames() const {
  const int p = predictor_->input_frames();
  return classifier_ ? std::max(p, classifier_->input_frames()) : p;
}

int Forecaster::window_frames() const {
  return predictor_->reads_half_steps() ? 2 * history_frames() - 1 : history_frames();
}

WindowConfig Forecaster::window_config(WindowConfig base) const {
  const auto& in = predictor_->spec().input;
  // A predictor that reads the frames half a model step back gets a window at twice the model rate.
  base.stride = predictor_->reads_half_steps() ? in.stride / 2 : in.stride;
  base.frames = window_frames();
  base.rows = in.rows;
  base.cols = in.cols;
  base.validate();
  return base;
}

int64_t Forecaster::step_ns(const WindowConfig& window) const {
  return static_cast<int64_t>(predictor_->spec().input.stride) * window.period_ns();
}

ForecastResult Forecaster::run(const Sampled& observed, int64_t step_ns) const {
  const auto need = static_cast<size_t>(window_frames());
  if (observed.frames.size() < need || observed.stamps_ns.size() != observed.frames.size())
    throw InvalidInput("forecast: window has " + std::to_string(observed.frames.size()) + " frames (" +
                       std::to_string(observed.stamps_ns.size()) + " stamps), needs " + std::to_string(need));
  if (step_ns <= 0) throw InvalidInput("forecast: step " + std::to_string(step_ns) + " ns must be > 0");
  ForecastResult r;
  const auto np = static_cast<size_t>(predictor_->input_frames());
  const bool half = predictor_->reads_half_steps();
  // Model-rate frames, oldest first (a half-step window: every other frame back from the newest).
  std::vector<Field> model_frames;
  const std::vector<Field>* frames = &observed.frames;
  if (half) {
    for (size_t k = 0; k < static_cast<size_t>(history_frames()); ++k)
      model_frames.push_back(observed.frames[observed.frames.size() - 1 - 2 * k]);
    std::reverse(model_frames.begin(), model_frames.end());
    frames = &model_frames;
  }
  int64_t t0 = monotonic_ns();
  // The last N_in model-rate frames (a half-step predictor also reads the frames between them).
  r.predicted = half ? predictor_->predict_stream(std::span(observed.frames).last(2 * np - 1), horizons_)
                     : predictor_->predict(std::span(*frames).last(np), horizons_);
  r.predict_ns = monotonic_ns() - t0;
  if (r.predicted.size() != static_cast<size_t>(horizons_))
    throw InvalidInput("forecast: predictor '" + predictor_->spec().arch + "' returned " +
                       std::to_string(r.predicted.size()) + " frames for " + std::to_string(horizons_) + " horizons");
  const int64_t newest = observed.stamps_ns.back();
  for (int h = 1; h <= horizons_; ++h) r.stamps_ns.push_back(newest + h * step_ns);
  if (!classifier_) return r;

  const auto nc = static_cast<size_t>(classifier_->input_frames());
  std::vector<Field> seq(frames->end() - static_cast<std::ptrdiff_t>(nc), frames->end());
  t0 = monotonic_ns();
  for (int h = 0; h < horizons_; ++h) {
    // Slide by one: drop the oldest frame, append prediction h+1, so the window ends in the prediction.
    seq.erase(seq.begin());
    seq.push_back(r.predicted[static_cast<size_t>(h)]);
    const auto p = classifier_->probabilities(seq);
    std::array<float, kNumEventClasses> a{};
    size_t best = 0;
    for (size_t c = 0; c < a.size() && c < p.size(); ++c) {
      a[c] = p[c];
      if (p[c] > p[best]) best = c;
    }
    r.probabilities.push_back(a);
    r.classes.push_back(static_cast<EventClass>(best));
  }
  r.classify_ns = monotonic_ns() - t0;
  return r;
}

int trained_horizons(const nn::ModelSpec& predictor, int fallback) {
  const auto it = predictor.hyper.find("horizons");
  if (it == predictor.hyper.end() || it->second < 1 || it->second > 1000) return fallback;
  return static_cast<int>(it->second);
}

}  // namespace tactile::inference
