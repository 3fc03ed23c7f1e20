#pragma once
// The model file format of tactile::nn (docs/training.md, "Model files"): a versioned, checksummed container
// of one trained network - its architecture name and hyperparameters, the input it expects (grid size,
// resampling stride, number of input frames, per-channel normalisation), the class names, free training
// notes, and named float32 tensors. Written by `tactile train` (libtorch), read by the services (Eigen).
//
// Layout (little-endian): "TACTMODL" | u32 version | u32 n | n bytes of JSON (everything but the tensor
// values) | u64 m | m bytes of float32 tensor data | u32 CRC-32 of all preceding bytes | "TMDE".
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tactile::nn {

constexpr uint32_t kModelFormatVersion = 1;

/// What the network reads. Fields are normalised per channel, x' = (x - mean) / std, before the network;
/// predictors return fields in pixels again.
struct InputSpec {
  int rows = 30;
  int cols = 30;
  int stride = 2;  ///< the network runs on every stride-th frame of the 30 Hz stream (tactile::dataset::resample)
  int n_in = 12;   ///< frames the network reads (the last n_in of the resampled window)
  float mean[2] = {0.f, 0.f};  ///< dX, dY
  float std[2] = {1.f, 1.f};
  bool operator==(const InputSpec&) const = default;
};

/// Architecture names: classifiers "lstm", "convlstm", "cnn_lstm"; predictors "pixelmotionnet", "prednet",
/// "convlstm_predictor".
struct ModelSpec {
  std::string arch;
  std::map<std::string, int64_t> hyper;  ///< sizes, e.g. {"hidden", 128}, {"fc", 64}; see make_*()
  InputSpec input;
  std::vector<std::string> classes;      ///< classifier outputs in order (tactile::kEventNames); empty for predictors
  std::map<std::string, std::string> info;  ///< free notes: "trained_by", "epochs", "val_accuracy", "command", ...
  bool is_classifier() const;
  /// hyper.at(key) with a clear error naming the model and key if absent.
  int64_t size(const std::string& key) const;
  /// A switch in hyper: absent or 0 is off, 1 on; any other value is an error naming the model and key.
  bool flag(const std::string& key) const;
  /// An optional size in hyper: absent or 0 is 0 (the part is off), otherwise size(key).
  int64_t optional_size(const std::string& key) const;
};

struct Tensor {
  std::vector<int64_t> shape;
  std::vector<float> data;
  int64_t numel() const;
};

struct ModelFile {
  ModelSpec spec;
  std::map<std::string, Tensor> tensors;
  /// The tensor `name` with exactly `shape`; InvalidInput naming the model, tensor, expected and actual
  /// shape otherwise.
  const Tensor& tensor(const std::string& name, const std::vector<int64_t>& shape) const;
};

/// Writes atomically (to "<path>.partial", then renamed). Throws IoError / InvalidInput.
void write_model_file(const std::filesystem::path& path, const ModelFile& model);
/// Serialised bytes of a model (what write_model_file writes).
std::string encode_model_file(const ModelFile& model);
/// Reads and checks magic, version, sizes, checksum, JSON and that every tensor's size matches its shape.
/// Throws IoError if the file cannot be read, InvalidInput (naming the file and the problem) otherwise.
ModelFile read_model_file(const std::filesystem::path& path);
ModelFile decode_model_file(const std::string& bytes, const std::string& origin);

}  // namespace tactile::nn
