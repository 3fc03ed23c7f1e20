#include "layers.hpp"

#include "gemm.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tactile/core/error.hpp"

namespace tactile::nn::detail {
namespace {

Mat as_mat(const Tensor& t, int64_t rows, int64_t cols) {
  Mat m(rows, cols);
  std::copy(t.data.begin(), t.data.end(), m.data());
  return m;
}
Vec as_vec(const Tensor& t) {
  Vec v(static_cast<Eigen::Index>(t.data.size()));
  std::copy(t.data.begin(), t.data.end(), v.data());
  return v;
}
inline float sigmoid(float x) { return 1.f / (1.f + std::exp(-x)); }

}  // namespace

Linear Linear::load(const ModelFile& f, const std::string& name, int64_t in, int64_t out) {
  Linear l;
  l.w = as_mat(f.tensor(name + ".weight", {out, in}), out, in);
  l.b = as_vec(f.tensor(name + ".bias", {out}));
  return l;
}

Conv2d Conv2d::load(const ModelFile& f, const std::string& name, int64_t in, int64_t out, int64_t k) {
  Conv2d c;
  c.k = static_cast<int>(k);
  c.w = as_mat(f.tensor(name + ".weight", {out, in, k, k}), out, in * k * k);
  c.b = as_vec(f.tensor(name + ".bias", {out}));
  return c;
}

Maps Conv2d::operator()(const Maps& x) const {
  const int H = x.h;
  const int W = x.w;
  const int cin = x.channels();
  const int kk = k * k;
  const int pad = k / 2;
  const Eigen::Index hw = static_cast<Eigen::Index>(H) * W;
  // im2col into a per-thread buffer (the layers of a network alternate between sizes; no allocation per call):
  // row (ci, ky, kx) is input channel ci shifted by (dy, dx) = (ky - pad, kx - pad), zero outside the image. In
  // the flattened channel that shift is one contiguous copy (offset dy W + dx); the columns it wraps around the
  // row ends, and the rows beyond the top and bottom, are then zeroed.
  thread_local std::vector<float> buffer;
  buffer.resize(static_cast<size_t>(cin) * kk * static_cast<size_t>(hw));
  for (int ci = 0; ci < cin; ++ci) {
    const float* src = x.m.row(ci).data();
    for (int ky = 0; ky < k; ++ky) {
      for (int kx = 0; kx < k; ++kx) {
        float* dst = buffer.data() + (static_cast<size_t>(ci) * kk + static_cast<size_t>(ky * k + kx)) * hw;
        const int dy = ky - pad;
        const int dx = kx - pad;
        const ptrdiff_t shift = static_cast<ptrdiff_t>(dy) * W + dx;
        const ptrdiff_t p0 = static_cast<ptrdiff_t>(std::clamp(-dy, 0, H)) * W;  // rows whose source row exists
        const ptrdiff_t p1 = std::max<ptrdiff_t>(p0, static_cast<ptrdiff_t>(std::clamp(H - dy, 0, H)) * W);
        const ptrdiff_t q0 = std::clamp<ptrdiff_t>(-shift, p0, p1), q1 = std::clamp<ptrdiff_t>(hw - shift, q0, p1);
        std::fill(dst, dst + q0, 0.f);
        std::copy(src + q0 + shift, src + q1 + shift, dst + q0);
        std::fill(dst + q1, dst + hw, 0.f);
        if (dx != 0)
          for (ptrdiff_t row = p0; row < p1; row += W) {
            const int c0 = dx < 0 ? 0 : std::max(0, W - dx), c1 = dx < 0 ? std::min(W, -dx) : W;
            for (int c = c0; c < c1; ++c) dst[row + c] = 0.f;
          }
      }
    }
  }
  Maps out;
  out.h = H;
  out.w = W;
  gemm_bias(w, Eigen::Map<const Mat>(buffer.data(), static_cast<Eigen::Index>(cin) * kk, hw), b, out.m);
  return out;
}

LstmCell LstmCell::load(const ModelFile& f, const std::string& name, int64_t in, int64_t hidden) {
  LstmCell l;
  l.w_ih = as_mat(f.tensor(name + ".weight_ih", {4 * hidden, in}), 4 * hidden, in);
  l.w_hh = as_mat(f.tensor(name + ".weight_hh", {4 * hidden, hidden}), 4 * hidden, hidden);
  l.b = as_vec(f.tensor(name + ".bias_ih", {4 * hidden})) + as_vec(f.tensor(name + ".bias_hh", {4 * hidden}));
  return l;
}

namespace {
// c' = f*c + i*tanh(g), h' = o*tanh(c') from the gate pre-activations g = [i, f, g, o].
void lstm_update(const Vec& g, Vec& h, Vec& c) {
  const Eigen::Index H = h.size();
  for (Eigen::Index j = 0; j < H; ++j) {
    const float i = sigmoid(g[j]);
    const float f = sigmoid(g[H + j]);
    const float gg = std::tanh(g[2 * H + j]);
    const float o = sigmoid(g[3 * H + j]);
    c[j] = f * c[j] + i * gg;
    h[j] = o * std::tanh(c[j]);
  }
}
}  // namespace

Vec LstmCell::run(const Eigen::MatrixXf& xs) const {
  const Eigen::Index H = w_hh.cols();
  Eigen::MatrixXf pre = w_ih * xs;  // all input projections in one product
  pre.colwise() += b;
  Vec h = Vec::Zero(H);
  Vec c = Vec::Zero(H);
  Vec g(4 * H);
  for (Eigen::Index t = 0; t < xs.cols(); ++t) {
    g.noalias() = pre.col(t);
    if (t > 0) g.noalias() += w_hh * h;
    lstm_update(g, h, c);
  }
  return h;
}

void LstmCell::step(const Vec& x, Vec& h, Vec& c) const {
  if (h.size() == 0) {
    h = Vec::Zero(w_hh.cols());
    c = h;
  }
  Vec g = b;
  g.noalias() += w_ih * x;
  g.noalias() += w_hh * h;
  lstm_update(g, h, c);
}

ConvLstmCell ConvLstmCell::load(const ModelFile& f, const std::string& name, int64_t in, int64_t hidden, int64_t k) {
  ConvLstmCell c;
  c.conv = Conv2d::load(f, name + ".conv", in + hidden, 4 * hidden, k);
  c.hidden = static_cast<int>(hidden);
  return c;
}

void ConvLstmCell::step(const Maps& x, Maps& h, Maps& c, const Vec* gate_bias) const {
  const Eigen::Index hw = static_cast<Eigen::Index>(x.h) * x.w;
  if (h.m.size() == 0) {
    h.m = Mat::Zero(hidden, hw);
    h.h = x.h;
    h.w = x.w;
    c = h;
  }
  Maps g = conv(concat(x, h));
  if (gate_bias != nullptr) g.m.colwise() += *gate_bias;
  // Eigen's vectorised logistic and tanh over whole gate blocks (rows [i, f, g, o] x H); the scalar std::tanh
  // took a fifth of a PixelMotionNet forecast.
  const Eigen::Index H = hidden;
  const auto G = g.m.array();
  c.m.array() = G.middleRows(H, H).logistic() * c.m.array() + G.topRows(H).logistic() * G.middleRows(2 * H, H).tanh();
  h.m.array() = G.middleRows(3 * H, H).logistic() * c.m.array().tanh();
}

Maps relu(Maps x) {
  x.m = x.m.cwiseMax(0.f);
  return x;
}

Maps maxpool2(const Maps& x) {
  Maps out;
  out.h = x.h / 2;
  out.w = x.w / 2;
  out.m.resize(x.m.rows(), static_cast<Eigen::Index>(out.h) * out.w);
  for (Eigen::Index c = 0; c < x.m.rows(); ++c) {
    const float* s = x.m.row(c).data();
    float* d = out.m.row(c).data();
    for (int y = 0; y < out.h; ++y) {
      for (int xx = 0; xx < out.w; ++xx) {
        const float* p = s + static_cast<ptrdiff_t>(2 * y) * x.w + 2 * xx;
        d[y * out.w + xx] = std::max(std::max(p[0], p[1]), std::max(p[x.w], p[x.w + 1]));
      }
    }
  }
  return out;
}

Maps upsample2(const Maps& x) {
  Maps out;
  out.h = x.h * 2;
  out.w = x.w * 2;
  out.m.resize(x.m.rows(), static_cast<Eigen::Index>(out.h) * out.w);
  for (Eigen::Index c = 0; c < x.m.rows(); ++c) {
    const float* s = x.m.row(c).data();
    float* d = out.m.row(c).data();
    for (int y = 0; y < out.h; ++y)
      for (int xx = 0; xx < out.w; ++xx) d[y * out.w + xx] = s[(y / 2) * x.w + xx / 2];
  }
  return out;
}

Maps concat(const Maps& a, const Maps& b) {
  if (a.h != b.h || a.w != b.w)
    throw Error("nn: concatenating maps of " + std::to_string(a.h) + "x" + std::to_string(a.w) + " and " +
                std::to_string(b.h) + "x" + std::to_string(b.w));
  Maps out;
  out.h = a.h;
  out.w = a.w;
  out.m.resize(a.m.rows() + b.m.rows(), a.m.cols());
  out.m.topRows(a.m.rows()) = a.m;
  out.m.bottomRows(b.m.rows()) = b.m;
  return out;
}

}  // namespace tactile::nn::detail
