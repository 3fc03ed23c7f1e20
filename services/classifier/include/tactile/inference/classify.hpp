#pragma once
// The classifier step of the inference stage (no DDS): a model-rate window in, a contact event out.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "tactile/core/events.hpp"
#include "tactile/inference/window.hpp"
#include "tactile/nn/nn.hpp"

namespace tactile::inference {

/// One decision of the classifier on one window.
struct Decision {
  EventClass event = EventClass::Noncontact;
  std::array<float, kNumEventClasses> probabilities{};  ///< softmax, class id order
  int64_t window_start_ns = 0;  ///< time of the oldest frame the model read
  int64_t window_end_ns = 0;    ///< time of the newest frame (the newest field)
  int interpolated = 0;         ///< frames of the window that were interpolated over missing fields
  int64_t forward_ns = 0;       ///< time the network took (monotonic clock)
};

/// `base` with what the model dictates: stride, frames = N_in and the model's grid. Throws InvalidInput if the
/// result is not a valid window config.
WindowConfig window_for(const nn::ModelSpec& model, WindowConfig base);

/// Runs the classifier on the last model.input_frames() frames of `window`. Throws InvalidInput if the
/// window is shorter than that or does not fit the model.
Decision classify(const nn::Classifier& model, const Sampled& window);

/// Where a model file is: `path` itself if it exists; else, for a relative path, $TACTILE_MODELS_DIR/<its file
/// name> if that variable is set and the file exists there. Throws IoError naming every place tried and how to
/// get a model (`what`: "classifier", "predictor").
std::filesystem::path resolve_model_path(const std::filesystem::path& path, const std::string& what);

/// A name and version for a model file, as carried in ContactEvent.model_name: "<file stem>@<8 hex digits of
/// the FNV-1a hash of the file's bytes>", e.g. "lstm@3f9a02c1". Throws IoError if the file cannot be read.
std::string model_label(const std::filesystem::path& file);

}  // namespace tactile::inference
