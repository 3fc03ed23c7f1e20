// The six networks. Each mirrors a torch module of tools/train (tactile/train/nets.hpp) tensor by tensor;
// tests/unit/nn/parity_test.cpp holds them equal within 1e-4.
#include <algorithm>
#include <cmath>

#include "layers.hpp"
#include "tactile/core/error.hpp"
#include "tactile/nn/nn.hpp"

namespace tactile::nn {
namespace {

using detail::Conv2d;
using detail::ConvLstmCell;
using detail::Linear;
using detail::LstmCell;
using detail::Maps;
using detail::Mat;
using detail::Vec;

// The last n_in frames of the window, normalised, as 2 x (rows*cols) maps.
std::vector<Maps> input_maps(std::span<const Field> window, const InputSpec& in, size_t n, const std::string& arch) {
  if (window.size() < n)
    throw InvalidInput("model '" + arch + "': window has " + std::to_string(window.size()) + " frames, needs " +
                       std::to_string(n));
  std::vector<Maps> out;
  out.reserve(n);
  for (size_t t = window.size() - n; t < window.size(); ++t) {
    const std::vector<float> v = normalise(window[t], in);
    Maps m;
    m.h = in.rows;
    m.w = in.cols;
    m.m = Eigen::Map<const Mat>(v.data(), 2, static_cast<Eigen::Index>(in.rows) * in.cols);
    out.push_back(std::move(m));
  }
  return out;
}

Field to_field(const Maps& m, const InputSpec& in) {
  Field f(in.rows, in.cols);
  for (size_t k = 0; k < f.size(); ++k) {
    f.dx[k] = m.m(0, static_cast<Eigen::Index>(k)) * in.std[0] + in.mean[0];
    f.dy[k] = m.m(1, static_cast<Eigen::Index>(k)) * in.std[1] + in.mean[1];
  }
  return f;
}

std::vector<float> to_std(const Vec& v) { return {v.data(), v.data() + v.size()}; }

// ---- classifiers ----

class LstmClassifier final : public Classifier {
 public:
  explicit LstmClassifier(const ModelFile& f) : Classifier(f.spec) {
    const int64_t d = 2 * int64_t{spec_.input.rows} * spec_.input.cols;
    const int64_t h = spec_.size("hidden");
    const int64_t fc = spec_.size("fc");
    const auto nc = static_cast<int64_t>(spec_.classes.size());
    lstm_ = LstmCell::load(f, "lstm", d, h);
    fc1_ = Linear::load(f, "fc1", h, fc);
    fc2_ = Linear::load(f, "fc2", fc, nc);
  }
  std::vector<float> logits(std::span<const Field> window) const override {
    const auto maps = input_maps(window, spec_.input, static_cast<size_t>(spec_.input.n_in), spec_.arch);
    const Eigen::Index d = maps[0].m.size();
    Eigen::MatrixXf xs(d, static_cast<Eigen::Index>(maps.size()));
    for (size_t t = 0; t < maps.size(); ++t)
      xs.col(static_cast<Eigen::Index>(t)) = Eigen::Map<const Vec>(maps[t].m.data(), d);
    const Vec h = lstm_.run(xs);
    return to_std(fc2_(fc1_(h).cwiseMax(0.f)));
  }

 private:
  LstmCell lstm_;
  Linear fc1_, fc2_;
};

class ConvLstmClassifier final : public Classifier {
 public:
  explicit ConvLstmClassifier(const ModelFile& f) : Classifier(f.spec) {
    const int64_t h = spec_.size("hidden");
    const int64_t fc = spec_.size("fc");
    const int64_t k = spec_.size("kernel");
    cell_ = ConvLstmCell::load(f, "cell", 2, h, k);
    fc1_ = Linear::load(f, "fc1", h * spec_.input.rows * spec_.input.cols, fc);
    fc2_ = Linear::load(f, "fc2", fc, static_cast<int64_t>(spec_.classes.size()));
  }
  std::vector<float> logits(std::span<const Field> window) const override {
    const auto maps = input_maps(window, spec_.input, static_cast<size_t>(spec_.input.n_in), spec_.arch);
    Maps h, c;
    for (const auto& x : maps) cell_.step(x, h, c);
    const Vec flat = Eigen::Map<const Vec>(h.m.data(), h.m.size());
    return to_std(fc2_(fc1_(flat).cwiseMax(0.f)));
  }

 private:
  ConvLstmCell cell_;
  Linear fc1_, fc2_;
};

class CnnLstmClassifier final : public Classifier {
 public:
  explicit CnnLstmClassifier(const ModelFile& f) : Classifier(f.spec) {
    const int64_t c1 = spec_.size("conv1");
    const int64_t c2 = spec_.size("conv2");
    const int64_t e = spec_.size("feature");
    const int64_t h = spec_.size("hidden");
    const int64_t fc = spec_.size("fc");
    conv1_ = Conv2d::load(f, "conv1", 2, c1, 5);
    conv2_ = Conv2d::load(f, "conv2", c1, c2, 3);
    const int64_t pooled = int64_t{spec_.input.rows / 4} * (spec_.input.cols / 4);
    proj_ = Linear::load(f, "proj", c2 * pooled, e);
    lstm_ = LstmCell::load(f, "lstm", e, h);
    fc1_ = Linear::load(f, "fc1", h, fc);
    fc2_ = Linear::load(f, "fc2", fc, static_cast<int64_t>(spec_.classes.size()));
  }
  std::vector<float> logits(std::span<const Field> window) const override {
    const auto maps = input_maps(window, spec_.input, static_cast<size_t>(spec_.input.n_in), spec_.arch);
    Eigen::MatrixXf xs(proj_.w.rows(), static_cast<Eigen::Index>(maps.size()));
    for (size_t t = 0; t < maps.size(); ++t) {
      const Maps a = detail::maxpool2(detail::relu(conv1_(maps[t])));
      const Maps b = detail::maxpool2(detail::relu(conv2_(a)));
      const Vec flat = Eigen::Map<const Vec>(b.m.data(), b.m.size());
      xs.col(static_cast<Eigen::Index>(t)) = proj_(flat).cwiseMax(0.f);
    }
    const Vec h = lstm_.run(xs);
    return to_std(fc2_(fc1_(h).cwiseMax(0.f)));
  }

 private:
  Conv2d conv1_, conv2_;
  Linear proj_;
  LstmCell lstm_;
  Linear fc1_, fc2_;
};

// ---- predictors ----

void check_history(std::span<const Field> history, int horizons, const std::string& arch) {
  if (history.empty()) throw InvalidInput("predictor '" + arch + "': empty history");
  if (horizons < 1 || horizons > 1000)
    throw InvalidInput("predictor '" + arch + "': horizons " + std::to_string(horizons) + " not in 1..1000");
}

class PixelMotionNet final : public Predictor {
 public:
  explicit PixelMotionNet(const ModelFile& f) : Predictor(f.spec) {
    const int64_t e = spec_.size("encoder");
    const int64_t h = spec_.size("hidden");
    const int64_t d = spec_.size("decoder");
    if (spec_.input.rows % 2 != 0 || spec_.input.cols % 2 != 0)
      throw InvalidInput("model 'pixelmotionnet': grid " + std::to_string(spec_.input.rows) + "x" +
                         std::to_string(spec_.input.cols) + " must have even sides");
    motion_input_ = spec_.flag("motion_input");
    half_step_ = spec_.flag("half_step");
    if (half_step_ && spec_.input.stride % 2 != 0)
      throw InvalidInput("model 'pixelmotionnet': half_step needs an even stride, the file has " +
                         std::to_string(spec_.input.stride));
    global_ = spec_.optional_size("global");
    enc_ = Conv2d::load(f, "enc", 2 + (motion_input_ ? 2 : 0) + (half_step_ ? 2 : 0), e, 3);
    if (global_ > 0) {
      glstm_ = LstmCell::load(f, "glstm", 2 * e, global_);
      gproj_ = Linear::load(f, "gproj", global_, 4 * h);
    }
    cell_ = ConvLstmCell::load(f, "cell", e, h, 3);
    dec1_ = Conv2d::load(f, "dec1", h + e, d, 3);
    dec2_ = Conv2d::load(f, "dec2", d, 2, 3);
  }
  std::vector<Field> rollout(std::span<const Field> history, std::span<const Field> mids,
                             int horizons) const override {
    check_history(history, horizons, spec_.arch);
    auto xs = input_maps(history, spec_.input, history.size(), spec_.arch);
    if (half_step_ && !mids.empty() && mids.size() + 1 != history.size())
      throw InvalidInput("predictor '" + spec_.arch + "': " + std::to_string(mids.size()) +
                         " half-step frames for a history of " + std::to_string(history.size()) + " (needs " +
                         std::to_string(history.size() - 1) + " or none)");
    const auto ms = half_step_ ? input_maps(mids, spec_.input, mids.size(), spec_.arch) : std::vector<Maps>{};
    State st;
    Maps y, prev;
    std::vector<Field> out;
    const size_t total = xs.size() + static_cast<size_t>(horizons) - 1;
    for (size_t t = 0; t < total; ++t) {
      Maps x = t < xs.size() ? xs[t] : y;
      const Maps* mid = t >= 1 && t < xs.size() && t - 1 < ms.size() ? &ms[t - 1] : nullptr;
      y = step(x, prev, mid, st);
      prev = std::move(x);
      if (t + 1 >= xs.size()) out.push_back(to_field(y, spec_.input));
    }
    return out;
  }

 private:
  struct State {
    Maps h, c;       // ConvLSTM
    Vec gh, gc;      // global LSTM (hyper "global")
  };
  // next = x + motion(x, state). The encoder reads x, with motion_input also the step x - prev (0 at the first
  // frame), with half_step also x - mid (the frame half a step back; the midpoint of prev and x where unknown).
  Maps step(const Maps& x, const Maps& prev, const Maps* mid, State& st) const {
    Maps in = x;
    const bool have_prev = prev.m.size() == x.m.size();
    if (motion_input_) {
      Maps d = x;
      if (have_prev) d.m -= prev.m;
      else d.m.setZero();
      in = detail::concat(in, d);
    }
    if (half_step_) {
      Maps d = x;
      if (mid != nullptr) d.m -= mid->m;
      else if (have_prev) d.m = 0.5f * (x.m - prev.m);
      else d.m.setZero();
      in = detail::concat(in, d);
    }
    const Maps e = detail::relu(enc_(in));
    const Maps p = detail::maxpool2(e);
    Vec gate_bias;
    if (global_ > 0) {  // an LSTM over the pooled features' mean and max, added to every cell's gates
      Vec g(2 * p.m.rows());
      g.head(p.m.rows()) = p.m.rowwise().mean();
      g.tail(p.m.rows()) = p.m.rowwise().maxCoeff();
      glstm_.step(g, st.gh, st.gc);
      gate_bias = gproj_(st.gh);
    }
    cell_.step(p, st.h, st.c, global_ > 0 ? &gate_bias : nullptr);
    const Maps d = detail::relu(dec1_(detail::concat(detail::upsample2(st.h), e)));
    Maps next = dec2_(d);
    next.m += x.m;
    return next;
  }
  bool motion_input_ = false, half_step_ = false;
  int64_t global_ = 0;
  Conv2d enc_;
  LstmCell glstm_;
  Linear gproj_;
  ConvLstmCell cell_;
  Conv2d dec1_, dec2_;
};

class ConvLstmPredictor final : public Predictor {
 public:
  explicit ConvLstmPredictor(const ModelFile& f) : Predictor(f.spec) {
    const int64_t h1 = spec_.size("hidden1");
    const int64_t h2 = spec_.size("hidden2");
    cell1_ = ConvLstmCell::load(f, "cell1", 2, h1, 3);
    cell2_ = ConvLstmCell::load(f, "cell2", h1, h2, 3);
    out_ = Conv2d::load(f, "out", h2, 2, 3);
  }
  std::vector<Field> rollout(std::span<const Field> history, std::span<const Field> /*mids*/,
                             int horizons) const override {
    check_history(history, horizons, spec_.arch);
    auto xs = input_maps(history, spec_.input, history.size(), spec_.arch);
    Maps h1, c1, h2, c2, y;
    std::vector<Field> out;
    const size_t total = xs.size() + static_cast<size_t>(horizons) - 1;
    for (size_t t = 0; t < total; ++t) {
      const Maps& x = t < xs.size() ? xs[t] : y;
      cell1_.step(x, h1, c1);
      cell2_.step(h1, h2, c2);
      y = out_(h2);
      if (t + 1 >= xs.size()) out.push_back(to_field(y, spec_.input));
    }
    return out;
  }

 private:
  ConvLstmCell cell1_, cell2_;
  Conv2d out_;
};

// Two-layer PredNet (Lotter et al.): per layer l a representation ConvLSTM R_l, a prediction
// Ahat_l = conv(R_l) (ReLU above the pixel layer), errors E_l = [ReLU(A_l - Ahat_l), ReLU(Ahat_l - A_l)] and
// the next layer's target A_{l+1} = maxpool(ReLU(conv(E_l))). R_l reads E_l of the previous step and the
// upsampled R_{l+1}; the top layer is updated first. The output is Ahat_0 for the next frame.
class PredNet final : public Predictor {
 public:
  explicit PredNet(const ModelFile& f) : Predictor(f.spec) {
    const int64_t r0 = spec_.size("hidden0");
    const int64_t r1 = spec_.size("hidden1");
    const int64_t a1 = spec_.size("channels1");
    if (spec_.input.rows % 2 != 0 || spec_.input.cols % 2 != 0)
      throw InvalidInput("model 'prednet': grid must have even sides");
    cell0_ = ConvLstmCell::load(f, "cell0", 4 + r1, r0, 3);
    cell1_ = ConvLstmCell::load(f, "cell1", 2 * a1, r1, 3);
    ahat0_ = Conv2d::load(f, "ahat0", r0, 2, 3);
    ahat1_ = Conv2d::load(f, "ahat1", r1, a1, 3);
    a1_ = Conv2d::load(f, "a1", 4, a1, 3);
    a1c_ = static_cast<int>(a1);
    r0c_ = static_cast<int>(r0);
    r1c_ = static_cast<int>(r1);
  }
  std::vector<Field> rollout(std::span<const Field> history, std::span<const Field> /*mids*/,
                             int horizons) const override {
    check_history(history, horizons, spec_.arch);
    auto xs = input_maps(history, spec_.input, history.size(), spec_.arch);
    const int H = spec_.input.rows;
    const int W = spec_.input.cols;
    auto zeros = [](int c, int h, int w) {
      Maps m;
      m.h = h;
      m.w = w;
      m.m = Mat::Zero(c, static_cast<Eigen::Index>(h) * w);
      return m;
    };
    Maps r0 = zeros(r0c_, H, W), c0 = r0, r1 = zeros(r1c_, H / 2, W / 2), c1 = r1;
    Maps pred = ahat0_(r0);
    std::vector<Field> out;
    const size_t total = xs.size() + static_cast<size_t>(horizons) - 1;
    for (size_t t = 0; t < total; ++t) {
      const Maps& a0 = t < xs.size() ? xs[t] : pred;
      const Maps e0 = errors(a0, pred);
      const Maps a1 = detail::maxpool2(detail::relu(a1_(e0)));
      const Maps ahat1 = detail::relu(ahat1_(r1));
      const Maps e1 = errors(a1, ahat1);
      cell1_.step(e1, r1, c1);
      cell0_.step(detail::concat(e0, detail::upsample2(r1)), r0, c0);
      pred = ahat0_(r0);
      if (t + 1 >= xs.size()) out.push_back(to_field(pred, spec_.input));
    }
    return out;
  }

 private:
  static Maps errors(const Maps& a, const Maps& ahat) {
    Maps e;
    e.h = a.h;
    e.w = a.w;
    e.m.resize(2 * a.m.rows(), a.m.cols());
    e.m.topRows(a.m.rows()) = (a.m - ahat.m).cwiseMax(0.f);
    e.m.bottomRows(a.m.rows()) = (ahat.m - a.m).cwiseMax(0.f);
    return e;
  }
  ConvLstmCell cell0_, cell1_;
  Conv2d ahat0_, ahat1_, a1_;
  int a1c_ = 0, r0c_ = 0, r1c_ = 0;
};

}  // namespace

std::vector<float> normalise(const Field& f, const InputSpec& in) {
  if (f.rows != in.rows || f.cols != in.cols || f.dx.size() != f.size() || f.dy.size() != f.size())
    throw InvalidInput("nn input: field is " + std::to_string(f.rows) + "x" + std::to_string(f.cols) + " with " +
                       std::to_string(f.dx.size()) + " values, the model needs " + std::to_string(in.rows) + "x" +
                       std::to_string(in.cols));
  std::vector<float> v(2 * f.size());
  for (size_t k = 0; k < f.size(); ++k) {
    if (!std::isfinite(f.dx[k]) || !std::isfinite(f.dy[k]))
      throw InvalidInput("nn input: non-finite displacement at cell " + std::to_string(k));
    v[k] = (f.dx[k] - in.mean[0]) / in.std[0];
    v[f.size() + k] = (f.dy[k] - in.mean[1]) / in.std[1];
  }
  return v;
}

std::vector<Field> resample_stream(std::span<const Field> frames, int stride, int max_frames) {
  if (stride < 1) throw InvalidInput("resample_stream: stride " + std::to_string(stride) + " < 1");
  std::vector<Field> out;
  for (ptrdiff_t i = static_cast<ptrdiff_t>(frames.size()) - 1; i >= 0 && static_cast<int>(out.size()) < max_frames;
       i -= stride)
    out.push_back(frames[static_cast<size_t>(i)]);
  std::reverse(out.begin(), out.end());
  return out;
}

Field mirrored(const Field& f, bool left_right, bool top_bottom) {
  if (f.rows < 0 || f.cols < 0 || f.dx.size() != f.size() || f.dy.size() != f.size())
    throw InvalidInput("mirrored: field is " + std::to_string(f.rows) + "x" + std::to_string(f.cols) + " with " +
                       std::to_string(f.dx.size()) + " / " + std::to_string(f.dy.size()) + " values");
  Field m(f.rows, f.cols);
  m.bounds = f.bounds;
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.cols; ++c) {
      const int sr = top_bottom ? f.rows - 1 - r : r, sc = left_right ? f.cols - 1 - c : c;
      m.x(r, c) = left_right ? -f.x(sr, sc) : f.x(sr, sc);
      m.y(r, c) = top_bottom ? -f.y(sr, sc) : f.y(sr, sc);
    }
  return m;
}

std::vector<Field> Predictor::predict(std::span<const Field> history, std::span<const Field> mids,
                                      int horizons) const {
  if (!spec_.flag("mirror_average")) return rollout(history, mids, horizons);
  std::vector<Field> sum;
  for (int m = 0; m < 4; ++m) {
    const bool lr = (m & 1) != 0, tb = (m & 2) != 0;
    auto mirror_all = [&](std::span<const Field> v) {
      std::vector<Field> out;
      out.reserve(v.size());
      for (const auto& f : v) out.push_back(mirrored(f, lr, tb));
      return out;
    };
    const auto h = mirror_all(history), md = mirror_all(mids);
    const auto out = mirror_all(rollout(h, md, horizons));  // a mirror is its own inverse
    if (sum.empty()) {
      sum = out;
      continue;
    }
    for (size_t k = 0; k < sum.size(); ++k)
      for (size_t c = 0; c < sum[k].size(); ++c) {
        sum[k].dx[c] += out[k].dx[c];
        sum[k].dy[c] += out[k].dy[c];
      }
  }
  for (auto& f : sum)
    for (size_t c = 0; c < f.size(); ++c) {
      f.dx[c] *= 0.25f;
      f.dy[c] *= 0.25f;
    }
  return sum;
}

std::vector<Field> Predictor::predict_stream(std::span<const Field> sensor_frames, int horizons) const {
  const int stride = spec_.input.stride;
  const auto history = resample_stream(sensor_frames, stride, input_frames());
  if (!reads_half_steps() || history.size() < 2) return predict(history, {}, horizons);
  // The frames half a stride before history[1..]: counted back from the newest one's predecessor by half.
  const size_t half = static_cast<size_t>(stride / 2);
  const auto mids = resample_stream(sensor_frames.first(sensor_frames.size() - half), stride,
                                    static_cast<int>(history.size()) - 1);
  return predict(history, mids, horizons);
}

std::vector<float> Classifier::probabilities(std::span<const Field> window) const {
  std::vector<float> z = logits(window);
  const float m = *std::max_element(z.begin(), z.end());
  float s = 0.f;
  for (auto& v : z) s += (v = std::exp(v - m));
  for (auto& v : z) v /= s;
  return z;
}

EventClass Classifier::most_likely(std::span<const float> p) {
  return static_cast<EventClass>(std::max_element(p.begin(), p.end()) - p.begin());
}

EventClass Classifier::classify(std::span<const Field> window) const { return most_likely(probabilities(window)); }

std::unique_ptr<Classifier> make_classifier(const ModelFile& model) {
  const ModelSpec& s = model.spec;
  if (!s.is_classifier())
    throw InvalidInput("model '" + s.arch + "' is not a classifier (lstm, convlstm, cnn_lstm)");
  if (s.classes.size() != kEventNames.size())
    throw InvalidInput("classifier '" + s.arch + "' has " + std::to_string(s.classes.size()) + " classes, expected " +
                       std::to_string(kEventNames.size()));
  for (size_t i = 0; i < s.classes.size(); ++i)
    if (s.classes[i] != kEventNames[i])
      throw InvalidInput("classifier '" + s.arch + "': class " + std::to_string(i) + " is '" + s.classes[i] +
                         "', this build expects '" + std::string(kEventNames[i]) + "'");
  if (s.arch == "lstm") return std::make_unique<LstmClassifier>(model);
  if (s.arch == "convlstm") return std::make_unique<ConvLstmClassifier>(model);
  return std::make_unique<CnnLstmClassifier>(model);
}

std::unique_ptr<Predictor> make_predictor(const ModelFile& model) {
  const std::string& a = model.spec.arch;
  if (a == "pixelmotionnet") return std::make_unique<PixelMotionNet>(model);
  if (a == "prednet") return std::make_unique<PredNet>(model);
  if (a == "convlstm_predictor") return std::make_unique<ConvLstmPredictor>(model);
  throw InvalidInput("model '" + a + "' is not a predictor (pixelmotionnet, prednet, convlstm_predictor)");
}

std::unique_ptr<Classifier> load_classifier(const std::filesystem::path& path) {
  try {
    return make_classifier(read_model_file(path));
  } catch (const InvalidInput& e) {
    throw InvalidInput(path.string() + ": " + e.what());
  }
}

std::unique_ptr<Predictor> load_predictor(const std::filesystem::path& path) {
  try {
    return make_predictor(read_model_file(path));
  } catch (const InvalidInput& e) {
    throw InvalidInput(path.string() + ": " + e.what());
  }
}

}  // namespace tactile::nn
