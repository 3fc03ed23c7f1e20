#include "tactile/train/nets.hpp"

#include "tactile/core/error.hpp"
#include "tactile/core/events.hpp"

namespace tactile::train {
namespace {

namespace F = torch::nn::functional;

torch::nn::Conv2d make_conv(int64_t in, int64_t out, int64_t k) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, k).padding(k / 2));
}

// gates = conv(cat[x, h]), chunks i, f, g, o (as tactile::nn::detail::ConvLstmCell).
struct ConvLstmCellImpl : torch::nn::Module {
  ConvLstmCellImpl(int64_t in, int64_t hidden, int64_t k) : hidden(hidden) {
    conv = register_module("conv", make_conv(in + hidden, 4 * hidden, k));
  }
  // h, c: undefined tensors on the first step mean zero state. gate_bias [B, 4H], if defined, is added to the
  // gates of every cell (a per-window input the same everywhere, e.g. a global context).
  void step(const torch::Tensor& x, torch::Tensor& h, torch::Tensor& c, const torch::Tensor& gate_bias = {}) {
    if (!h.defined()) {
      h = torch::zeros({x.size(0), hidden, x.size(2), x.size(3)}, x.options());
      c = torch::zeros_like(h);
    }
    auto pre = conv->forward(torch::cat({x, h}, 1));
    if (gate_bias.defined()) pre = pre + gate_bias.unsqueeze(2).unsqueeze(3);
    auto g = pre.chunk(4, 1);
    c = torch::sigmoid(g[1]) * c + torch::sigmoid(g[0]) * torch::tanh(g[2]);
    h = torch::sigmoid(g[3]) * torch::tanh(c);
  }
  int64_t hidden;
  torch::nn::Conv2d conv{nullptr};
};
TORCH_MODULE(ConvLstmCell);

torch::Tensor run_lstm(torch::nn::LSTMCell& cell, const torch::Tensor& xs) {  // xs [B, T, D] -> last h
  torch::Tensor h = torch::zeros({xs.size(0), cell->options.hidden_size()}, xs.options());
  torch::Tensor c = torch::zeros_like(h);
  for (int64_t t = 0; t < xs.size(1); ++t) {
    auto hc = cell->forward(xs.select(1, t), std::make_tuple(h, c));
    h = std::get<0>(hc);
    c = std::get<1>(hc);
  }
  return h;
}

torch::Tensor upsample2(const torch::Tensor& x) { return x.repeat_interleave(2, 2).repeat_interleave(2, 3); }

class Classifier : public NetImpl {
 public:
  using NetImpl::NetImpl;
  torch::Tensor predict(const torch::Tensor&, int) override {
    throw InvalidInput("model '" + spec_.arch + "' is a classifier, not a predictor");
  }

 protected:
  int64_t classes() const { return static_cast<int64_t>(spec_.classes.size()); }
  torch::Tensor head(const torch::Tensor& h) {  // dropout 0.5 -> FC -> ReLU -> dropout 0.5 -> FC
    auto z = torch::relu(fc1->forward(F::dropout(h, F::DropoutFuncOptions().p(0.5).training(is_training()))));
    return fc2->forward(F::dropout(z, F::DropoutFuncOptions().p(0.5).training(is_training())));
  }
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};

class LstmNet final : public Classifier {
 public:
  explicit LstmNet(nn::ModelSpec s) : Classifier(std::move(s)) {
    const int64_t d = 2 * int64_t{spec_.input.rows} * spec_.input.cols;
    lstm = register_module("lstm", torch::nn::LSTMCell(d, spec_.size("hidden")));
    fc1 = register_module("fc1", torch::nn::Linear(spec_.size("hidden"), spec_.size("fc")));
    fc2 = register_module("fc2", torch::nn::Linear(spec_.size("fc"), classes()));
  }
  torch::Tensor classify(const torch::Tensor& x) override {
    return head(run_lstm(lstm, x.flatten(2)));
  }
  torch::nn::LSTMCell lstm{nullptr};
};

class ConvLstmNet final : public Classifier {
 public:
  explicit ConvLstmNet(nn::ModelSpec s) : Classifier(std::move(s)) {
    const int64_t h = spec_.size("hidden");
    cell = register_module("cell", ConvLstmCell(2, h, spec_.size("kernel")));
    fc1 = register_module("fc1", torch::nn::Linear(h * spec_.input.rows * spec_.input.cols, spec_.size("fc")));
    fc2 = register_module("fc2", torch::nn::Linear(spec_.size("fc"), classes()));
  }
  torch::Tensor classify(const torch::Tensor& x) override {
    torch::Tensor h, c;
    for (int64_t t = 0; t < x.size(1); ++t) cell->step(x.select(1, t), h, c);
    return head(h.flatten(1));
  }
  ConvLstmCell cell{nullptr};
};

class CnnLstmNet final : public Classifier {
 public:
  explicit CnnLstmNet(nn::ModelSpec s) : Classifier(std::move(s)) {
    const int64_t pooled = int64_t{spec_.input.rows / 4} * (spec_.input.cols / 4);
    conv1 = register_module("conv1", make_conv(2, spec_.size("conv1"), 5));
    conv2 = register_module("conv2", make_conv(spec_.size("conv1"), spec_.size("conv2"), 3));
    proj = register_module("proj", torch::nn::Linear(spec_.size("conv2") * pooled, spec_.size("feature")));
    lstm = register_module("lstm", torch::nn::LSTMCell(spec_.size("feature"), spec_.size("hidden")));
    fc1 = register_module("fc1", torch::nn::Linear(spec_.size("hidden"), spec_.size("fc")));
    fc2 = register_module("fc2", torch::nn::Linear(spec_.size("fc"), classes()));
  }
  torch::Tensor classify(const torch::Tensor& x) override {
    const int64_t b = x.size(0), t = x.size(1);
    auto f = x.reshape({b * t, 2, x.size(3), x.size(4)});
    f = torch::max_pool2d(torch::relu(conv1->forward(f)), 2);
    f = torch::max_pool2d(torch::relu(conv2->forward(f)), 2);
    f = torch::relu(proj->forward(f.flatten(1))).reshape({b, t, -1});
    return head(run_lstm(lstm, f));
  }
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::Linear proj{nullptr};
  torch::nn::LSTMCell lstm{nullptr};
};

class Predictor : public NetImpl {
 public:
  using NetImpl::NetImpl;
  torch::Tensor classify(const torch::Tensor&) override {
    throw InvalidInput("model '" + spec_.arch + "' is a predictor, not a classifier");
  }
  torch::Tensor predict(const torch::Tensor& x, int horizons) override { return predict(x, horizons, {}); }
  // `mirror_average` (evaluation only): the mean of the rollouts of the four mirror images, each mirrored back.
  torch::Tensor predict(const torch::Tensor& x, int horizons, const torch::Tensor& mids) override {
    if (is_training() || !spec_.flag("mirror_average")) return rollout(x, horizons, mids);
    torch::Tensor sum;
    for (int m = 0; m < 4; ++m) {
      const bool lr = (m & 1) != 0, tb = (m & 2) != 0;
      auto out = mirror(rollout(mirror(x, lr, tb), horizons, mids.defined() ? mirror(mids, lr, tb) : mids), lr, tb);
      sum = sum.defined() ? sum + out : out;
    }
    return sum * 0.25;
  }

 protected:
  torch::Tensor mirror(const torch::Tensor& x, bool lr, bool tb) const {
    return mirror_fields(x, lr, tb, spec_.input.mean, spec_.input.std);
  }
  torch::Tensor rollout(const torch::Tensor& x, int horizons, const torch::Tensor& mids) {
    reset();
    std::vector<torch::Tensor> out;
    torch::Tensor y;
    const int64_t total = x.size(1) + horizons - 1;
    for (int64_t t = 0; t < total; ++t) {
      mid_ = mids.defined() && t >= 1 && t < x.size(1) ? mids.select(1, t - 1) : torch::Tensor();
      y = step(t < x.size(1) ? x.select(1, t) : y);
      out.push_back(y);
    }
    return torch::stack(out, 1);
  }

  torch::Tensor mid_;  // the frame half a step before this step's input, if known
  virtual void reset() = 0;
  virtual torch::Tensor step(const torch::Tensor& x) = 0;  // frame t -> prediction of frame t+1
};

class PixelMotionNetImpl final : public Predictor {
 public:
  explicit PixelMotionNetImpl(nn::ModelSpec s) : Predictor(std::move(s)) {
    const int64_t e = spec_.size("encoder"), h = spec_.size("hidden"), d = spec_.size("decoder");
    motion_input_ = spec_.flag("motion_input");
    global_ = spec_.optional_size("global");
    half_step_ = spec_.flag("half_step");
    enc = register_module("enc", make_conv(2 + (motion_input_ ? 2 : 0) + (half_step_ ? 2 : 0), e, 3));
    if (global_ > 0) {
      glstm = register_module("glstm", torch::nn::LSTMCell(2 * e, global_));
      gproj = register_module("gproj", torch::nn::Linear(global_, 4 * h));
    }
    cell = register_module("cell", ConvLstmCell(e, h, 3));
    dec1 = register_module("dec1", make_conv(h + e, d, 3));
    dec2 = register_module("dec2", make_conv(d, 2, 3));
  }
  void reset() override { h_ = c_ = prev_ = gh_ = gc_ = torch::Tensor(); }
  torch::Tensor step(const torch::Tensor& x) override {
    std::vector<torch::Tensor> in{x};
    if (motion_input_)  // the encoder also reads the step from the previous frame (0 at the first)
      in.push_back(prev_.defined() ? x - prev_ : torch::zeros_like(x));
    if (half_step_)  // ... and the step from the frame half a step back (the midpoint beyond the input)
      in.push_back(mid_.defined() ? x - mid_ : prev_.defined() ? 0.5 * (x - prev_) : torch::zeros_like(x));
    prev_ = x;
    auto e = torch::relu(enc->forward(torch::cat(in, 1)));
    auto p = torch::max_pool2d(e, 2);
    torch::Tensor gate_bias;
    if (global_ > 0) {  // global context: an LSTM over the pooled features' mean and max, added to every cell's gates
      auto g = torch::cat({p.mean({2, 3}), p.amax({2, 3})}, 1);
      if (!gh_.defined()) gh_ = gc_ = torch::zeros({g.size(0), global_}, g.options());
      std::tie(gh_, gc_) = glstm->forward(g, std::make_tuple(gh_, gc_));
      gate_bias = gproj->forward(gh_);
    }
    cell->step(p, h_, c_, gate_bias);
    auto d = torch::relu(dec1->forward(torch::cat({upsample2(h_), e}, 1)));
    return x + dec2->forward(d);  // the skip connection: current frame + predicted pixel motion
  }
  torch::nn::Conv2d enc{nullptr}, dec1{nullptr}, dec2{nullptr};
  ConvLstmCell cell{nullptr};
  torch::nn::LSTMCell glstm{nullptr};
  torch::nn::Linear gproj{nullptr};

 private:
  bool motion_input_ = false, half_step_ = false;
  int64_t global_ = 0;
  torch::Tensor h_, c_, prev_, gh_, gc_;
};

class ConvLstmPredictorImpl final : public Predictor {
 public:
  explicit ConvLstmPredictorImpl(nn::ModelSpec s) : Predictor(std::move(s)) {
    cell1 = register_module("cell1", ConvLstmCell(2, spec_.size("hidden1"), 3));
    cell2 = register_module("cell2", ConvLstmCell(spec_.size("hidden1"), spec_.size("hidden2"), 3));
    out = register_module("out", make_conv(spec_.size("hidden2"), 2, 3));
  }
  void reset() override { h1_ = c1_ = h2_ = c2_ = torch::Tensor(); }
  torch::Tensor step(const torch::Tensor& x) override {
    cell1->step(x, h1_, c1_);
    cell2->step(h1_, h2_, c2_);
    return out->forward(h2_);
  }
  ConvLstmCell cell1{nullptr}, cell2{nullptr};
  torch::nn::Conv2d out{nullptr};

 private:
  torch::Tensor h1_, c1_, h2_, c2_;
};

class PredNetImpl final : public Predictor {
 public:
  explicit PredNetImpl(nn::ModelSpec s) : Predictor(std::move(s)) {
    const int64_t r0 = spec_.size("hidden0"), r1 = spec_.size("hidden1"), a1c = spec_.size("channels1");
    cell0 = register_module("cell0", ConvLstmCell(4 + r1, r0, 3));
    cell1 = register_module("cell1", ConvLstmCell(2 * a1c, r1, 3));
    ahat0 = register_module("ahat0", make_conv(r0, 2, 3));
    ahat1 = register_module("ahat1", make_conv(r1, a1c, 3));
    a1 = register_module("a1", make_conv(4, a1c, 3));
  }
  void reset() override { r0_ = c0_ = r1_ = c1_ = pred_ = torch::Tensor(); }
  torch::Tensor step(const torch::Tensor& x) override {
    if (!r0_.defined()) {
      const int64_t b = x.size(0), h = x.size(2), w = x.size(3);
      r0_ = torch::zeros({b, cell0->hidden, h, w}, x.options());
      c0_ = torch::zeros_like(r0_);
      r1_ = torch::zeros({b, cell1->hidden, h / 2, w / 2}, x.options());
      c1_ = torch::zeros_like(r1_);
      pred_ = ahat0->forward(r0_);
    }
    auto e0 = errors(x, pred_);
    auto t1 = torch::max_pool2d(torch::relu(a1->forward(e0)), 2);
    auto e1 = errors(t1, torch::relu(ahat1->forward(r1_)));
    cell1->step(e1, r1_, c1_);
    cell0->step(torch::cat({e0, upsample2(r1_)}, 1), r0_, c0_);
    pred_ = ahat0->forward(r0_);
    return pred_;
  }
  ConvLstmCell cell0{nullptr}, cell1{nullptr};
  torch::nn::Conv2d ahat0{nullptr}, ahat1{nullptr}, a1{nullptr};

 private:
  static torch::Tensor errors(const torch::Tensor& a, const torch::Tensor& ahat) {
    return torch::cat({torch::relu(a - ahat), torch::relu(ahat - a)}, 1);
  }
  torch::Tensor r0_, c0_, r1_, c1_, pred_;
};

}  // namespace

torch::Tensor mirror_fields(torch::Tensor x, bool left_right, bool top_bottom, const float mean[2], const float sd[2]) {
  for (int axis = 0; axis < 2; ++axis) {
    if (!(axis == 0 ? left_right : top_bottom)) continue;
    x = x.flip({axis == 0 ? -1 : -2});
    auto c = x.select(-3, axis).neg() - 2.0 * mean[axis] / sd[axis];
    x = axis == 0 ? torch::stack({c, x.select(-3, 1)}, -3) : torch::stack({x.select(-3, 0), c}, -3);
  }
  return x;
}

nn::ModelSpec default_spec(const std::string& arch) {
  nn::ModelSpec s;
  s.arch = arch;
  if (arch == "lstm") {
    s.hyper = {{"hidden", 128}, {"fc", 64}};
  } else if (arch == "convlstm") {
    s.hyper = {{"hidden", 8}, {"fc", 64}, {"kernel", 3}};
  } else if (arch == "cnn_lstm") {
    s.hyper = {{"conv1", 8}, {"conv2", 16}, {"feature", 64}, {"hidden", 64}, {"fc", 32}};
  } else if (arch == "pixelmotionnet") {
    s.hyper = {{"encoder", 16}, {"hidden", 16}, {"decoder", 16}};
  } else if (arch == "prednet") {
    s.hyper = {{"hidden0", 8}, {"hidden1", 16}, {"channels1", 8}};
  } else if (arch == "convlstm_predictor") {
    s.hyper = {{"hidden1", 8}, {"hidden2", 8}};
  } else {
    throw InvalidInput("unknown architecture '" + arch +
                       "' (lstm, convlstm, cnn_lstm, pixelmotionnet, prednet, convlstm_predictor)");
  }
  if (s.is_classifier()) {
    for (auto n : kEventNames) s.classes.emplace_back(n);
    s.input.n_in = 12;
  } else {
    s.input.n_in = 10;
    s.hyper["horizons"] = 5;
  }
  return s;
}

std::shared_ptr<NetImpl> make_net(const nn::ModelSpec& spec) {
  const auto& a = spec.arch;
  if (a == "lstm") return std::make_shared<LstmNet>(spec);
  if (a == "convlstm") return std::make_shared<ConvLstmNet>(spec);
  if (a == "cnn_lstm") return std::make_shared<CnnLstmNet>(spec);
  if (a == "pixelmotionnet") return std::make_shared<PixelMotionNetImpl>(spec);
  if (a == "prednet") return std::make_shared<PredNetImpl>(spec);
  if (a == "convlstm_predictor") return std::make_shared<ConvLstmPredictorImpl>(spec);
  throw InvalidInput("unknown architecture '" + a + "'");
}

nn::ModelFile export_model(NetImpl& net) {
  nn::ModelFile f;
  f.spec = net.spec();
  torch::NoGradGuard ng;
  for (const auto& p : net.named_parameters()) {
    nn::Tensor t;
    auto v = p.value().detach().to(torch::kFloat32).contiguous().cpu();
    t.shape = v.sizes().vec();
    t.data.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
    f.tensors.emplace(p.key(), std::move(t));
  }
  return f;
}

void import_weights(NetImpl& net, const nn::ModelFile& file) {
  torch::NoGradGuard ng;
  for (auto& p : net.named_parameters()) {
    const nn::Tensor& t = file.tensor(p.key(), p.value().sizes().vec());
    p.value().copy_(torch::from_blob(const_cast<float*>(t.data.data()), p.value().sizes(), torch::kFloat32));
  }
}

}  // namespace tactile::train
