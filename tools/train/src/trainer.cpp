#include "tactile/train/trainer.hpp"

#include <torch/torch.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/progress.hpp"
#include "tactile/core/time.hpp"
#include "tactile/train/nets.hpp"

namespace tactile::train {
namespace {

namespace fs = std::filesystem;

torch::Tensor as_tensor(Windows& w) {
  return torch::from_blob(w.x.data(), {w.n, w.t, 2, w.rows, w.cols}, torch::kFloat32);
}

std::vector<int64_t> shuffled(int64_t n, uint64_t seed) {
  std::vector<int64_t> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  std::mt19937_64 rng(seed);
  for (size_t i = idx.size(); i > 1; --i) std::swap(idx[i - 1], idx[rng() % i]);
  return idx;
}

void set_lr(torch::optim::Optimizer& opt, double lr) {
  for (auto& g : opt.param_groups()) g.options().set_lr(lr);
}

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Loss {
  double loss = 0, acc = 0;
  double frame1 = 0;  // predictors' validation: the frame-1 MSE in px^2
};

// Mirrors the normalised windows of a batch ({n, t, 2, rows, cols}) by per-window flags drawn from rng:
// bit 0 left-right, bit 1 top-bottom (mirror_fields).
torch::Tensor mirrored(const torch::Tensor& x, std::mt19937_64& rng, const float mean[2], const float sd[2]) {
  std::vector<torch::Tensor> out;
  for (int64_t i = 0; i < x.size(0); ++i) {
    const auto bits = rng() & 3u;
    out.push_back(mirror_fields(x[i], (bits & 1u) != 0, (bits & 2u) != 0, mean, sd));
  }
  return torch::stack(out, 0);
}

// Every key an inference switch, every value 0 or 1, and the model a predictor (the only switch is one).
void check_inference_switches(const nn::ModelSpec& spec, const std::map<std::string, int64_t>& switches) {
  for (const auto& [k, v] : switches) {
    if (std::find(kInferenceSwitches.begin(), kInferenceSwitches.end(), k) == kInferenceSwitches.end())
      throw InvalidInput("'" + k + "' changes what the weights compute; only inference switches (mirror_average) " +
                         "can be set on a trained model");
    if (v != 0 && v != 1) throw InvalidInput("switch '" + k + "' = " + std::to_string(v) + " (0 or 1)");
    if (spec.is_classifier()) throw InvalidInput("'" + k + "' is a predictor switch, the model is a classifier");
  }
}

}  // namespace

bool predictor_class(EventClass c) {
  return c == EventClass::TranslationalSlip || c == EventClass::RotationalSlip || c == EventClass::Stable ||
         c == EventClass::Noncontact;
}

Windows make_windows(const std::vector<const dataset::Sample*>& samples, int stride, int frames, int drop_newest) {
  Windows w;
  if (samples.empty()) return w;
  const Field& f0 = samples.front()->frames.front();
  w.rows = f0.rows;
  w.cols = f0.cols;
  w.t = frames;
  const size_t per = f0.size();
  w.x.reserve(samples.size() * static_cast<size_t>(frames) * 2 * per);
  for (const auto* s : samples) {
    if (static_cast<int>(s->frames.size()) <= drop_newest)
      throw InvalidInput("sample of object '" + s->object + "' has " + std::to_string(s->frames.size()) +
                         " frames, too few for stride phase " + std::to_string(drop_newest));
    const auto r = dataset::resample(std::span(s->frames).first(s->frames.size() - static_cast<size_t>(drop_newest)),
                                     stride);
    if (static_cast<int>(r.size()) < frames)
      throw InvalidInput("sample of object '" + s->object + "' has " + std::to_string(r.size()) +
                         " frames after resampling with stride " + std::to_string(stride) +
                         (drop_newest ? " at phase " + std::to_string(drop_newest) : std::string()) + ", needs " +
                         std::to_string(frames) + (drop_newest ? " (--phases needs stride - 1 frames more)" : ""));
    for (size_t t = r.size() - static_cast<size_t>(frames); t < r.size(); ++t) {
      if (r[t].rows != w.rows || r[t].cols != w.cols)
        throw InvalidInput("sample of object '" + s->object + "' has a " + std::to_string(r[t].rows) + "x" +
                           std::to_string(r[t].cols) + " field, others are " + std::to_string(w.rows) + "x" +
                           std::to_string(w.cols));
      w.x.insert(w.x.end(), r[t].dx.begin(), r[t].dx.end());
      w.x.insert(w.x.end(), r[t].dy.begin(), r[t].dy.end());
    }
    w.y.push_back(static_cast<int64_t>(s->label));
    ++w.n;
  }
  return w;
}

std::string history_csv(const std::vector<EpochStats>& h) {
  std::ostringstream o;
  o << "epoch,train_loss,train_acc,val_loss,val_acc,lr,seconds,cpu_seconds\n";
  for (const auto& e : h)
    o << e.epoch << ',' << e.train_loss << ',' << e.train_acc << ',' << e.val_loss << ',' << e.val_acc << ','
      << e.lr << ',' << e.seconds << ',' << e.cpu_seconds << '\n';
  return o.str();
}

TrainResult train(const dataset::Dataset& data, const TrainConfig& cfg_in) {
  TrainConfig cfg = cfg_in;
  const int64_t t0 = monotonic_ns();
  nn::ModelSpec spec = default_spec(cfg.arch);
  for (const auto& [k, v] : cfg.hyper) spec.hyper[k] = v;
  const bool classifier = spec.is_classifier();
  if (cfg.n_in <= 0) cfg.n_in = spec.input.n_in;
  if (cfg.lr <= 0) cfg.lr = classifier ? 4e-5 : 6e-5;
  if (!classifier) spec.hyper["horizons"] = cfg.horizons;
  if (cfg.batch < 1 || cfg.max_epochs < 1 || cfg.stride < 1 || cfg.horizons < 1)
    throw InvalidInput("train: batch, epochs, stride and horizons must be >= 1");
  if (!std::isfinite(cfg.horizon_weight_power) || cfg.horizon_weight_power < 0 || cfg.horizon_weight_power > 10)
    throw InvalidInput("train: horizon weight power " + std::to_string(cfg.horizon_weight_power) + " not in 0..10");
  if (!std::isfinite(cfg.ema) || cfg.ema < 0 || cfg.ema >= 1)
    throw InvalidInput("train: EMA decay " + std::to_string(cfg.ema) + " not in [0, 1)");
  if (cfg.horizon_weight_power > 0 && !cfg.future_loss)
    throw InvalidInput("train: a horizon weight power needs the future-frame loss (--future-loss)");
  spec.input.n_in = cfg.n_in;
  spec.input.stride = cfg.stride;
  // Inference-only switches (mirror_average) do not change training or its validation: the net is built without
  // them and the exported file carries them.
  std::map<std::string, int64_t> inference_switches;
  for (const auto& k : kInferenceSwitches)
    if (auto it = spec.hyper.find(k); it != spec.hyper.end()) {
      inference_switches[k] = it->second;
      spec.hyper.erase(it);
    }
  check_inference_switches(spec, inference_switches);
  torch::set_num_threads(cfg.threads);

  // Windows: classifiers read the last n_in frames; predictors the last n_in + horizons - 1 ... as many as
  // the loss needs (inputs then targets).
  const int frames = classifier ? cfg.n_in : cfg.n_in + cfg.horizons;
  auto pick = [&](dataset::Split s) {
    std::vector<const dataset::Sample*> v;
    for (const auto& x : data.samples)
      if (x.split == s && (classifier || predictor_class(x.label))) v.push_back(&x);
    return v;
  };
  auto train_s = pick(dataset::Split::Train);
  const auto val_s = pick(dataset::Split::Validation);
  if (train_s.empty() || val_s.empty())
    throw InvalidInput("train: the dataset has " + std::to_string(train_s.size()) + " training and " +
                       std::to_string(val_s.size()) + " validation windows usable for '" + cfg.arch + "'");
  if (cfg.max_train > 0 && static_cast<int>(train_s.size()) > cfg.max_train) {
    const auto idx = shuffled(static_cast<int64_t>(train_s.size()), cfg.seed ^ 0xabcdefu);
    std::vector<const dataset::Sample*> sub;
    for (int i = 0; i < cfg.max_train; ++i) sub.push_back(train_s[static_cast<size_t>(idx[static_cast<size_t>(i)])]);
    train_s = std::move(sub);
  }
  // PixelMotionNet `half_step` also reads the sensor frame between two model frames: its windows are kept at
  // the sensor's rate (every frame of the model frames' span) and split into the two in the loss.
  const bool half_step = !classifier && spec.flag("half_step");
  if (half_step && cfg.stride % 2 != 0)
    throw InvalidInput("train: half_step needs an even stride (the frame half a step back), not " +
                       std::to_string(cfg.stride));
  auto windows = [&](const std::vector<const dataset::Sample*>& v, int phase) {
    return half_step ? make_windows(v, 1, cfg.stride * (frames - 1) + 1, phase)
                     : make_windows(v, cfg.stride, frames, phase);
  };
  Windows tw = windows(train_s, 0);
  Windows vw = windows(val_s, 0);
  spec.input.rows = static_cast<int>(tw.rows);
  spec.input.cols = static_cast<int>(tw.cols);

  // Per-channel normalisation from the training windows.
  {
    double s[2] = {0, 0}, q[2] = {0, 0};
    const size_t per = static_cast<size_t>(tw.rows * tw.cols);
    size_t n = 0;
    for (size_t base = 0; base < tw.x.size(); base += 2 * per, n += per)
      for (int c = 0; c < 2; ++c)
        for (size_t k = 0; k < per; ++k) {
          const double v = tw.x[base + static_cast<size_t>(c) * per + k];
          s[c] += v;
          q[c] += v * v;
        }
    for (int c = 0; c < 2; ++c) {
      const double m = s[c] / static_cast<double>(n);
      spec.input.mean[c] = static_cast<float>(m);
      spec.input.std[c] = static_cast<float>(std::max(1e-3, std::sqrt(std::max(0.0, q[c] / n - m * m))));
    }
  }
  auto normed = [&](Windows& w) {
    auto mean = torch::tensor({spec.input.mean[0], spec.input.mean[1]}).reshape({1, 1, 2, 1, 1});
    auto sd = torch::tensor({spec.input.std[0], spec.input.std[1]}).reshape({1, 1, 2, 1, 1});
    return ((as_tensor(w) - mean) / sd).contiguous();
  };
  // Stride phases (TrainConfig::phases): the training windows of every phase, phase-major ({P * n, ...}), and
  // their labels (an episode's in every phase); the normalisation stays the paper's phase's.
  const int phases = cfg.phases ? cfg.stride : 1;
  const int64_t n_train = static_cast<int64_t>(tw.n);
  torch::Tensor xtrain = normed(tw);
  if (phases > 1) {
    std::vector<torch::Tensor> all{xtrain};
    for (int p = 1; p < phases; ++p) {
      Windows twp = windows(train_s, p);
      all.push_back(normed(twp));
    }
    xtrain = torch::cat(all, 0);
  }
  const torch::Tensor xval = normed(vw);
  const torch::Tensor ytrain = torch::tensor(tw.y).repeat({phases}), yval = torch::tensor(vw.y);

  torch::manual_seed(cfg.seed);
  auto net = make_net(spec);
  std::unique_ptr<torch::optim::Optimizer> opt_ptr;
  if (cfg.optimizer == "adam")
    opt_ptr = std::make_unique<torch::optim::Adam>(net->parameters(),
                                                   torch::optim::AdamOptions(cfg.lr).weight_decay(cfg.weight_decay));
  else if (cfg.optimizer == "adamw")
    opt_ptr = std::make_unique<torch::optim::AdamW>(net->parameters(),
                                                    torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
  else
    throw InvalidInput("train: optimizer '" + cfg.optimizer + "' is not adam or adamw");
  torch::optim::Optimizer& opt = *opt_ptr;
  // Weight averaging (TrainConfig::ema): the average, and the swap that puts it in (or takes it out of) the net.
  const auto params = net->parameters();
  std::vector<torch::Tensor> avg;
  int64_t ema_steps = 0;
  if (cfg.ema > 0)
    for (const auto& p : params) avg.push_back(p.detach().clone());
  auto swap_average = [&] {  // exchanges the net's weights and the average (twice: back as before)
    torch::NoGradGuard ng;
    for (size_t i = 0; i < avg.size(); ++i) {
      auto w = params[i].detach().clone();
      params[i].copy_(avg[i]);
      avg[i] = w;
    }
  };

  // Horizon k's weight in the training loss, k^-p scaled to mean 1 ([1, horizons, 1, 1, 1]; undefined: alike).
  torch::Tensor horizon_weights;
  if (cfg.horizon_weight_power > 0) {
    std::vector<float> w(static_cast<size_t>(cfg.horizons));
    double sum = 0;
    for (int k = 0; k < cfg.horizons; ++k)
      sum += (w[static_cast<size_t>(k)] = static_cast<float>(std::pow(k + 1.0, -cfg.horizon_weight_power)));
    for (auto& v : w) v = static_cast<float>(v * cfg.horizons / sum);
    horizon_weights = torch::tensor(w).reshape({1, cfg.horizons, 1, 1, 1});
  }
  // Loss of one batch; predictors: MSE over every predicted frame (teacher-forced inside the input, fed back
  // beyond it); `future_only` restricts it to the horizons (the validation metric).
  auto batch_loss = [&](const torch::Tensor& x, const torch::Tensor& y, bool future_only, Loss& acc_out) {
    if (classifier) {
      auto z = net->classify(x);
      acc_out.acc += z.argmax(1).eq(y).sum().item<double>();
      return torch::nn::functional::cross_entropy(z, y);
    }
    torch::Tensor frames_x = x, mids;
    if (half_step) {  // sensor-rate window: model frames 0, stride, ...; mids halfway between them
      frames_x = x.slice(1, 0, x.size(1), cfg.stride);
      mids = x.slice(1, cfg.stride / 2, x.size(1), cfg.stride).slice(1, 0, cfg.n_in - 1);
    }
    auto inputs = frames_x.slice(1, 0, cfg.n_in);
    auto out = net->predict(inputs, cfg.horizons, mids);  // predicts frames 1 .. n_in + horizons - 1
    auto target = frames_x.slice(1, 1, cfg.n_in + cfg.horizons);
    if (future_only) {
      auto of = out.slice(1, cfg.n_in - 1), tf = target.slice(1, cfg.n_in - 1);
      if (!torch::GradMode::is_enabled()) {  // validation: frame-1 MSE in px^2 (per channel times its std^2)
        auto d = (of.select(1, 0) - tf.select(1, 0)).pow(2).mean({0, 2, 3});
        acc_out.frame1 += (d[0].item<double>() * spec.input.std[0] * spec.input.std[0] +
                           d[1].item<double>() * spec.input.std[1] * spec.input.std[1]) * 0.5 * of.size(0);
        return torch::mse_loss(of, tf);
      }
      if (horizon_weights.defined()) return ((of - tf).pow(2) * horizon_weights).mean();  // training only
      return torch::mse_loss(of, tf);
    }
    return torch::mse_loss(out, target);
  };
  auto evaluate = [&]() {
    torch::NoGradGuard ng;
    net->eval();
    Loss L;
    const int64_t n = xval.size(0);
    for (int64_t b = 0; b < n; b += 128) {
      const int64_t e = std::min(n, b + 128);
      L.loss += batch_loss(xval.slice(0, b, e), yval.slice(0, b, e), true, L).item<double>() * static_cast<double>(e - b);
    }
    L.loss /= static_cast<double>(n);
    L.acc /= static_cast<double>(n);
    L.frame1 /= static_cast<double>(n);
    return L;
  };

  TrainResult result;
  int start_epoch = 1;
  double best = std::numeric_limits<double>::infinity();
  int bad = 0;
  nn::ModelFile best_model;
  const fs::path ck = cfg.checkpoint_dir;
  if (!ck.empty()) fs::create_directories(ck);
  if (cfg.resume && !ck.empty() && fs::exists(ck / "state.json")) {
    std::ifstream in(ck / "state.json");
    const auto j = nlohmann::json::parse(in);
    if (j.at("arch").get<std::string>() != cfg.arch || j.at("seed").get<uint64_t>() != cfg.seed ||
        j.at("n_in").get<int>() != cfg.n_in)
      throw InvalidInput("resume: checkpoint in '" + ck.string() + "' is for " + j.at("arch").get<std::string>() +
                         " seed " + std::to_string(j.at("seed").get<uint64_t>()) + " n_in " +
                         std::to_string(j.at("n_in").get<int>()) + ", not this run");
    torch::serialize::InputArchive am, ao;
    am.load_from((ck / "model.pt").string());
    net->load(am);
    if (cfg.ema > 0) {
      if (!j.contains("ema_steps") || !fs::exists(ck / "ema.pt"))
        throw InvalidInput("resume: checkpoint in '" + ck.string() + "' has no weight average (trained without --ema)");
      torch::serialize::InputArchive ae;
      ae.load_from((ck / "ema.pt").string());
      for (size_t i = 0; i < avg.size(); ++i) ae.read(std::to_string(i), avg[i]);
      ema_steps = j.at("ema_steps").get<int64_t>();
    } else if (j.contains("ema_steps")) {
      throw InvalidInput("resume: checkpoint in '" + ck.string() + "' was trained with --ema");
    }
    ao.load_from((ck / "optim.pt").string());
    opt.load(ao);
    start_epoch = j.at("epoch").get<int>() + 1;
    best = j.at("best").get<double>();
    bad = j.at("bad").get<int>();
    result.best_epoch = j.at("best_epoch").get<int>();
    for (const auto& e : j.at("history"))
      result.history.push_back({e[0].get<int>(), e[1].get<double>(), e[2].get<double>(), e[3].get<double>(),
                                e[4].get<double>(), e[5].get<double>(), e[6].get<double>(),
                                e.size() > 7 ? e[7].get<double>() : 0.0});
    best_model = nn::read_model_file(ck / "best.tnn");
    if (bad >= cfg.patience) start_epoch = cfg.max_epochs + 1;  // had already stopped early
  }

  for (int epoch = start_epoch; epoch <= cfg.max_epochs; ++epoch) {
    const int64_t e0 = monotonic_ns();
    const double c0 = cpu_now();
    const double lr = cfg.lr * std::pow(cfg.lr_decay, epoch - 1);
    set_lr(opt, lr);
    torch::manual_seed(cfg.seed * 1000003u + static_cast<uint64_t>(epoch));  // dropout masks
    auto order = shuffled(n_train, cfg.seed * 7919u + static_cast<uint64_t>(epoch));
    if (phases > 1) {
      std::mt19937_64 phase_rng(cfg.seed * 15485863u + static_cast<uint64_t>(epoch));
      for (auto& i : order) i += n_train * static_cast<int64_t>(phase_rng() % static_cast<uint64_t>(phases));
    }
    const auto order_t = torch::tensor(order);
    std::mt19937_64 mirror_rng(cfg.seed * 104729u + static_cast<uint64_t>(epoch));
    net->train();
    Loss L;
    int64_t seen = 0;
    const int64_t nb = (n_train + cfg.batch - 1) / cfg.batch;
    std::optional<ProgressBar> bar;
    if (cfg.progress)
      bar.emplace("epoch " + std::to_string(epoch) + "/" + std::to_string(cfg.max_epochs) + " " + cfg.arch,
                  static_cast<uint64_t>(nb));
    for (int64_t b = 0; b < nb; ++b) {
      const auto idx = order_t.slice(0, b * cfg.batch, std::min<int64_t>(n_train, (b + 1) * cfg.batch));
      const auto x = cfg.mirror ? mirrored(xtrain.index_select(0, idx), mirror_rng, spec.input.mean, spec.input.std)
                                : xtrain.index_select(0, idx);
      const auto y = ytrain.index_select(0, idx);
      opt.zero_grad();
      auto loss = batch_loss(x, y, cfg.future_loss, L);
      loss.backward();
      opt.step();
      if (cfg.ema > 0) {
        torch::NoGradGuard ng;
        const double d = std::min(cfg.ema, (1.0 + static_cast<double>(ema_steps)) / (10.0 + static_cast<double>(ema_steps)));
        for (size_t i = 0; i < avg.size(); ++i) avg[i].mul_(d).add_(params[i].detach(), 1.0 - d);
        ++ema_steps;
      }
      L.loss += loss.item<double>() * static_cast<double>(idx.size(0));
      seen += idx.size(0);
      if (bar) {
        char s[96];
        if (classifier)
          std::snprintf(s, sizeof s, "loss %.4f acc %.1f%%", L.loss / static_cast<double>(seen),
                        100.0 * L.acc / static_cast<double>(seen));
        else
          std::snprintf(s, sizeof s, "mse %.5f", L.loss / static_cast<double>(seen));
        bar->tick(1, s);
      }
    }
    if (cfg.ema > 0) swap_average();  // validate (and export) the average
    const Loss V = evaluate();
    EpochStats st{epoch, L.loss / static_cast<double>(seen), L.acc / static_cast<double>(seen), V.loss, V.acc, lr,
                  static_cast<double>(monotonic_ns() - e0) * 1e-9, cpu_now() - c0};
    result.history.push_back(st);
    if (bar) {
      char s[128];
      if (classifier)
        std::snprintf(s, sizeof s, "loss %.4f acc %.1f%% | val loss %.4f acc %.2f%%", st.train_loss,
                      100 * st.train_acc, st.val_loss, 100 * st.val_acc);
      else
        std::snprintf(s, sizeof s, "mse %.5f | val future mse %.5f, frame 1 %.4f px^2", st.train_loss, st.val_loss,
                      V.frame1);
      bar->finish(s);
    }
    if (V.loss < best) {
      best = V.loss;
      bad = 0;
      result.best_epoch = epoch;
      net->eval();
      best_model = export_model(*net);
    } else {
      ++bad;
    }
    if (cfg.ema > 0) swap_average();  // back to the raw weights, which train on
    const bool early_stop = bad >= cfg.patience;
    const bool stop = early_stop || !another_epoch_fits(static_cast<double>(monotonic_ns() - t0) * 1e-9, st.seconds,
                                                        cfg.time_budget_s);
    if (!ck.empty()) {
      torch::serialize::OutputArchive am, ao;
      net->save(am);
      am.save_to((ck / "model.pt").string());
      opt.save(ao);
      ao.save_to((ck / "optim.pt").string());
      if (cfg.ema > 0) {
        torch::serialize::OutputArchive ae;
        for (size_t i = 0; i < avg.size(); ++i) ae.write(std::to_string(i), avg[i]);
        ae.save_to((ck / "ema.pt").string());
      }
      nn::write_model_file(ck / "best.tnn", best_model);
      nlohmann::json j;
      j["arch"] = cfg.arch;
      j["seed"] = cfg.seed;
      j["n_in"] = cfg.n_in;
      j["epoch"] = epoch;
      j["best"] = best;
      j["bad"] = bad;  // a resumed run stops at once if this reached the patience (early stopping is final)
      j["best_epoch"] = result.best_epoch;
      if (cfg.ema > 0) j["ema_steps"] = ema_steps;
      j["history"] = nlohmann::json::array();
      for (const auto& e : result.history)
        j["history"].push_back({e.epoch, e.train_loss, e.train_acc, e.val_loss, e.val_acc, e.lr, e.seconds, e.cpu_seconds});
      std::ofstream out(ck / "state.json.partial");
      out << j.dump(1);
      out.close();
      fs::rename(ck / "state.json.partial", ck / "state.json");
    }
    if (stop) break;
  }
  result.end_epoch = result.history.empty() ? 0 : result.history.back().epoch;
  result.seconds = static_cast<double>(monotonic_ns() - t0) * 1e-9;
  result.model = std::move(best_model);
  for (const auto& [k, v] : inference_switches) result.model.spec.hyper[k] = v;
  auto& info = result.model.spec.info;
  info["best_epoch"] = std::to_string(result.best_epoch);
  info["end_epoch"] = std::to_string(result.end_epoch);
  info["train_windows"] = std::to_string(tw.n);
  info["val_windows"] = std::to_string(vw.n);
  info["seed"] = std::to_string(cfg.seed);
  info["lr"] = std::to_string(cfg.lr);
  info["lr_decay"] = std::to_string(cfg.lr_decay);
  info["weight_decay"] = std::to_string(cfg.weight_decay);
  info["optimizer"] = cfg.optimizer;
  info["batch"] = std::to_string(cfg.batch);
  info["threads"] = std::to_string(cfg.threads);
  info["mirror"] = cfg.mirror ? "1" : "0";
  if (cfg.ema > 0) info["ema"] = std::to_string(cfg.ema);
  info["phases"] = std::to_string(phases);
  if (!classifier) {
    info["future_loss"] = cfg.future_loss ? "1" : "0";
    info["horizon_weight_power"] = std::to_string(cfg.horizon_weight_power);
  }
  info["history"] = history_csv(result.history);
  // Summed over the epochs of every run that contributed (a resumed run keeps the earlier epochs' times).
  double epoch_seconds = 0, cpu_seconds = 0;
  for (const auto& e : result.history) epoch_seconds += e.seconds, cpu_seconds += e.cpu_seconds;
  info["train_seconds"] = std::to_string(static_cast<int>(std::lround(epoch_seconds)));
  info["train_cpu_seconds"] = std::to_string(static_cast<int>(std::lround(cpu_seconds)));
  info["stride"] = std::to_string(cfg.stride);
  {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", best);
    info["best_val_loss"] = b;
    for (const auto& e : result.history)
      if (e.epoch == result.best_epoch) {
        std::snprintf(b, sizeof b, "%.6g", e.val_acc);
        info["best_val_acc"] = b;
      }
  }
  return result;
}

nn::ModelFile with_inference_switches(nn::ModelFile model, const std::map<std::string, int64_t>& switches) {
  check_inference_switches(model.spec, switches);
  for (const auto& [k, v] : switches) model.spec.hyper[k] = v;
  return model;
}

bool another_epoch_fits(double elapsed_s, double last_epoch_s, double budget_s) {
  return budget_s <= 0 || elapsed_s + last_epoch_s <= budget_s;
}

}  // namespace tactile::train
