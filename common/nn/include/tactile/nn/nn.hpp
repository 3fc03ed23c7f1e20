#pragma once
// tactile::nn - inference of the trained networks on Eigen (no libtorch), for the services.
//
//   auto clf = tactile::nn::load_classifier("models/lstm.tnn");
//   // window: the last frames at the model's rate: resample the 30 Hz stream with clf->spec().input.stride
//   // (tactile::nn::resample_stream) and pass at least clf->input_frames() fields; the last ones are used.
//   std::vector<float> p = clf->probabilities(window);   // one value per clf->spec().classes
//
//   auto pred = tactile::nn::load_predictor("models/pixelmotionnet.tnn");
//   std::vector<tactile::Field> future = pred->predict(history, 5);  // horizons 1..5, each one model step
//
// Every call is const and thread-safe (scratch memory is per call); one object can serve several sensors.
// Inputs with the wrong grid size or non-finite values are rejected with InvalidInput.
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/core/field.hpp"
#include "tactile/nn/model_file.hpp"

namespace tactile::nn {

class Classifier {
 public:
  virtual ~Classifier() = default;
  const ModelSpec& spec() const { return spec_; }
  /// Frames the network reads (N_in), at the model rate.
  int input_frames() const { return spec_.input.n_in; }
  /// Class probabilities (softmax) in spec().classes order, from the last input_frames() of `window`.
  std::vector<float> probabilities(std::span<const Field> window) const;
  /// Pre-softmax scores.
  virtual std::vector<float> logits(std::span<const Field> window) const = 0;
  /// argmax of probabilities() as an event class (the classes are tactile::kEventNames in order).
  EventClass classify(std::span<const Field> window) const;
  /// The class of the largest of `probabilities` (what classify() returns for them).
  static EventClass most_likely(std::span<const float> probabilities);

 protected:
  explicit Classifier(ModelSpec spec) : spec_(std::move(spec)) {}
  ModelSpec spec_;
};

class Predictor {
 public:
  virtual ~Predictor() = default;
  const ModelSpec& spec() const { return spec_; }
  /// Frames of history the network was trained with (it accepts any number >= 1).
  int input_frames() const { return spec_.input.n_in; }
  /// Runs the network over `history` (model rate, oldest first) and rolls it out: element k-1 of the
  /// result is the predicted field k model steps after the newest history frame (k = 1..horizons); each
  /// prediction is fed back as the next input.
  std::vector<Field> predict(std::span<const Field> history, int horizons) const { return predict(history, {}, horizons); }
  /// The same, with the sensor frames half a model step before history[1..] (mids[j-1] lies between history[j-1]
  /// and history[j]; history.size() - 1 of them, or none) for a network that reads them (reads_half_steps());
  /// others ignore them. Beyond the history, or without mids, the midpoint of the two frames stands in.
  /// A model with the switch `mirror_average` returns the mean of the rollouts of the four mirror images of the
  /// input (left-right, top-bottom, both), each mirrored back: four times the work.
  std::vector<Field> predict(std::span<const Field> history, std::span<const Field> mids, int horizons) const;
  /// True if the network reads the sensor frames between its model frames (PixelMotionNet `half_step`).
  bool reads_half_steps() const { return spec_.flag("half_step"); }
  /// predict() from a stream at the sensor's rate (oldest first): its newest frame is the newest history frame;
  /// the history is every stride-th frame back from it (the last input_frames() of them) and, for
  /// reads_half_steps(), the frames half a stride before them.
  std::vector<Field> predict_stream(std::span<const Field> sensor_frames, int horizons) const;

 protected:
  explicit Predictor(ModelSpec spec) : spec_(std::move(spec)) {}
  /// One rollout of the network (predict() without the mirror average).
  virtual std::vector<Field> rollout(std::span<const Field> history, std::span<const Field> mids,
                                     int horizons) const = 0;
  ModelSpec spec_;
};

/// The field mirrored left-right (columns reversed, dX negated) if `left_right`, top-bottom (rows reversed, dY
/// negated) if `top_bottom`; the contact events map onto themselves (a slip stays a slip).
Field mirrored(const Field& f, bool left_right, bool top_bottom);

/// Builds the network a model file describes. InvalidInput if the file is not a classifier (predictor), has
/// an unknown architecture, missing or mis-shaped tensors, or (classifiers) class names that are not
/// tactile::kEventNames in order.
std::unique_ptr<Classifier> make_classifier(const ModelFile& model);
std::unique_ptr<Predictor> make_predictor(const ModelFile& model);
std::unique_ptr<Classifier> load_classifier(const std::filesystem::path& path);
std::unique_ptr<Predictor> load_predictor(const std::filesystem::path& path);

/// The model-rate frames of a 30 Hz stream: every stride-th frame counted back from the newest (the same
/// rule as tactile::dataset::resample), oldest first, at most `max_frames` of them (the newest ones).
std::vector<Field> resample_stream(std::span<const Field> frames, int stride, int max_frames);

/// The network input of one frame: (dX - mean0)/std0 then (dY - mean1)/std1, row-major (2 x rows x cols).
/// Throws InvalidInput if the frame is not rows x cols or holds a non-finite value.
std::vector<float> normalise(const Field& f, const InputSpec& in);

}  // namespace tactile::nn
