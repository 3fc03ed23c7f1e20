#pragma once
// The six networks as libtorch modules, tensor for tensor the same as the Eigen inference in tactile::nn
// (common/nn/src/models.cpp). Only the training tools and the parity tests link this.
#include <torch/torch.h>

#include <memory>
#include <string>

#include "tactile/nn/model_file.hpp"

namespace tactile::train {

/// Normalised fields x [..., 2, H, W] mirrored left-right (columns reversed, dX negated) and/or top-bottom (rows
/// reversed, dY negated). In raw units a mirrored component is -d; normalised, (-d - m) / s = -x - 2 m / s.
torch::Tensor mirror_fields(torch::Tensor x, bool left_right, bool top_bottom, const float mean[2], const float sd[2]);

/// Default sizes per architecture, chosen for this 2-core CPU machine (docs/training.md).
nn::ModelSpec default_spec(const std::string& arch);

/// Base of all six: classifiers map x [B, T, 2, H, W] (normalised) to logits [B, classes]; predictors map
/// x [B, T, 2, H, W] and a number of horizons K to predictions [B, T - 1 + K, 2, H, W], where output t
/// predicts frame t + 1 (outputs T-1 .. T+K-2 are the rollout beyond the input, fed back one by one).
class NetImpl : public torch::nn::Module {
 public:
  explicit NetImpl(nn::ModelSpec spec) : spec_(std::move(spec)) {}
  const nn::ModelSpec& spec() const { return spec_; }
  virtual torch::Tensor classify(const torch::Tensor& x) = 0;
  virtual torch::Tensor predict(const torch::Tensor& x, int horizons) = 0;
  /// Predictors that read the frame half a model step back (PixelMotionNet `half_step`): mids [B, T-1, 2, H, W],
  /// mids[:, j-1] the sensor frame between x[:, j-1] and x[:, j]. Beyond the input the midpoint of the two
  /// frames stands in for it. Others ignore mids.
  virtual torch::Tensor predict(const torch::Tensor& x, int horizons, const torch::Tensor& mids) {
    (void)mids;
    return predict(x, horizons);
  }

 protected:
  nn::ModelSpec spec_;
};

/// Builds the module spec.arch names, with fresh weights from torch's current RNG state (seed it first).
/// Throws InvalidInput on an unknown architecture.
std::shared_ptr<NetImpl> make_net(const nn::ModelSpec& spec);

/// The module's parameters as a model file (spec + one tensor per parameter, named as torch names them).
nn::ModelFile export_model(NetImpl& net);
/// Copies the tensors of a model file into the module's parameters (same names and shapes).
void import_weights(NetImpl& net, const nn::ModelFile& file);

}  // namespace tactile::train
