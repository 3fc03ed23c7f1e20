#pragma once
// Eigen building blocks with libtorch's semantics (same weight layouts, gate order and padding), so a
// tensor exported from a torch module drops in unchanged. Feature maps are C x (H*W) row-major matrices,
// the memory layout of a contiguous torch tensor [C, H, W].
#include <Eigen/Core>
#include <string>

#include "tactile/nn/model_file.hpp"

namespace tactile::nn::detail {

using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vec = Eigen::VectorXf;

/// Feature map with its spatial size.
struct Maps {
  Mat m;  // C x (h*w)
  int h = 0;
  int w = 0;
  int channels() const { return static_cast<int>(m.rows()); }
};

/// torch.nn.Linear: y = W x + b, W [out, in].
struct Linear {
  Mat w;
  Vec b;
  static Linear load(const ModelFile& f, const std::string& name, int64_t in, int64_t out);
  Vec operator()(const Vec& x) const { return w * x + b; }
  int64_t in() const { return w.cols(); }
};

/// torch.nn.Conv2d with stride 1, "same" zero padding (k odd), weight [out, in, k, k], bias [out].
struct Conv2d {
  Mat w;  // out x (in*k*k)
  Vec b;
  int k = 3;
  static Conv2d load(const ModelFile& f, const std::string& name, int64_t in, int64_t out, int64_t k);
  Maps operator()(const Maps& x) const;
};

/// torch.nn.LSTMCell: gates = W_ih x + b_ih + W_hh h + b_hh, chunks i, f, g, o.
struct LstmCell {
  Mat w_ih;  // 4H x D
  Mat w_hh;  // 4H x H
  Vec b;     // b_ih + b_hh
  static LstmCell load(const ModelFile& f, const std::string& name, int64_t in, int64_t hidden);
  int64_t hidden() const { return w_hh.cols(); }
  /// Runs over the columns of xs (D x T, one frame per column) from zero state; returns the last h.
  Vec run(const Eigen::MatrixXf& xs) const;
  /// One step from (h, c), updated in place (zero-size on the first step means zero state).
  void step(const Vec& x, Vec& h, Vec& c) const;
};

/// ConvLSTM cell: gates = Conv2d(cat[x, h]) with 4*H output channels, chunks i, f, g, o;
/// c' = f*c + i*tanh(g), h' = o*tanh(c'). Tensors <name>.conv.weight [4H, in+H, k, k], <name>.conv.bias [4H].
struct ConvLstmCell {
  Conv2d conv;
  int hidden = 0;
  static ConvLstmCell load(const ModelFile& f, const std::string& name, int64_t in, int64_t hidden, int64_t k);
  /// One step; h and c are updated in place (zero-size on the first step means zero state). gate_bias (4H), if
  /// given, is added to the gates of every cell.
  void step(const Maps& x, Maps& h, Maps& c, const Vec* gate_bias = nullptr) const;
};

Maps relu(Maps x);
/// max_pool2d(kernel 2, stride 2, floor).
Maps maxpool2(const Maps& x);
/// Nearest-neighbour upsampling by 2 (torch interpolate(scale_factor=2, mode="nearest")).
Maps upsample2(const Maps& x);
/// Rows stacked: cat([a, b], dim=0).
Maps concat(const Maps& a, const Maps& b);

}  // namespace tactile::nn::detail
