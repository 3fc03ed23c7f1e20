#pragma once
// Small models with seeded random weights, made with the tactile::nn API, for tests of the inference
// services (plumbing, windowing, determinism - not accuracy). Shared by tests/unit/{classifier,predictor}.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/core/field.hpp"
#include "tactile/nn/model_file.hpp"

namespace tactile::test {

inline nn::Tensor random_tensor(std::vector<int64_t> shape, std::mt19937& rng, float scale) {
  nn::Tensor t;
  t.shape = std::move(shape);
  std::uniform_real_distribution<float> u(-scale, scale);
  t.data.resize(static_cast<size_t>(t.numel()));
  for (auto& v : t.data) v = u(rng);
  return t;
}

/// LSTM classifier (tactile::nn "lstm"): hidden, fc sizes; N_in n_in; stride 2; grid rows x cols.
inline nn::ModelFile random_lstm(uint32_t seed, int n_in = 12, int hidden = 16, int fc = 8, int rows = 30, int cols = 30,
                                 int stride = 2) {
  std::mt19937 rng(seed);
  nn::ModelFile m;
  m.spec.arch = "lstm";
  m.spec.hyper = {{"hidden", hidden}, {"fc", fc}};
  for (auto n : kEventNames) m.spec.classes.emplace_back(n);
  m.spec.input.rows = rows;
  m.spec.input.cols = cols;
  m.spec.input.n_in = n_in;
  m.spec.input.stride = stride;
  m.spec.info = {{"note", "random weights, for tests only"}, {"seed", std::to_string(seed)}};
  const int64_t d = 2LL * rows * cols, h = hidden;
  m.tensors["lstm.weight_ih"] = random_tensor({4 * h, d}, rng, 0.05f);
  m.tensors["lstm.weight_hh"] = random_tensor({4 * h, h}, rng, 0.3f);
  m.tensors["lstm.bias_ih"] = random_tensor({4 * h}, rng, 0.1f);
  m.tensors["lstm.bias_hh"] = random_tensor({4 * h}, rng, 0.1f);
  m.tensors["fc1.weight"] = random_tensor({fc, h}, rng, 0.5f);
  m.tensors["fc1.bias"] = random_tensor({fc}, rng, 0.1f);
  m.tensors["fc2.weight"] = random_tensor({kNumEventClasses, fc}, rng, 1.0f);
  m.tensors["fc2.bias"] = random_tensor({kNumEventClasses}, rng, 0.3f);
  return m;
}

/// PixelMotionNet predictor (tactile::nn "pixelmotionnet") with small channel counts.
inline nn::ModelFile random_pixelmotionnet(uint32_t seed, int n_in = 10, int channels = 4, int rows = 30, int cols = 30,
                                           int stride = 2, int horizons = 5) {
  std::mt19937 rng(seed);
  nn::ModelFile m;
  m.spec.arch = "pixelmotionnet";
  m.spec.hyper = {{"encoder", channels}, {"hidden", channels}, {"decoder", channels}, {"horizons", horizons}};
  m.spec.input.rows = rows;
  m.spec.input.cols = cols;
  m.spec.input.n_in = n_in;
  m.spec.input.stride = stride;
  m.spec.info = {{"note", "random weights, for tests only"}, {"seed", std::to_string(seed)}};
  const int64_t e = channels, h = channels, dd = channels;
  m.tensors["enc.weight"] = random_tensor({e, 2, 3, 3}, rng, 0.2f);
  m.tensors["enc.bias"] = random_tensor({e}, rng, 0.05f);
  m.tensors["cell.conv.weight"] = random_tensor({4 * h, e + h, 3, 3}, rng, 0.1f);
  m.tensors["cell.conv.bias"] = random_tensor({4 * h}, rng, 0.05f);
  m.tensors["dec1.weight"] = random_tensor({dd, h + e, 3, 3}, rng, 0.1f);
  m.tensors["dec1.bias"] = random_tensor({dd}, rng, 0.05f);
  m.tensors["dec2.weight"] = random_tensor({2, dd, 3, 3}, rng, 0.05f);
  m.tensors["dec2.bias"] = random_tensor({2}, rng, 0.01f);
  return m;
}

/// A smooth synthetic field for frame index n (30 Hz): a translation growing with n plus a seeded pattern.
inline Field synthetic_field(int64_t n, uint32_t seed = 1, int rows = 30, int cols = 30) {
  Field f(rows, cols);
  std::mt19937 rng(seed * 7919u + static_cast<uint32_t>(n));
  std::normal_distribution<float> noise(0.f, 0.05f);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      f.x(r, c) = 0.02f * static_cast<float>(n) + 0.01f * static_cast<float>(r - rows / 2) + noise(rng);
      f.y(r, c) = 0.3f * std::sin(0.1f * static_cast<float>(n) + 0.2f * static_cast<float>(c)) + noise(rng);
    }
  return f;
}

}  // namespace tactile::test
