// A small training run (CI): the loss must fall; checkpoints resume to the same weights; the exported
// model runs in tactile::nn and agrees with what training measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "scratch.hpp"
#include "tactile/core/error.hpp"
#include "tactile/nn/nn.hpp"
#include "tactile/train/trainer.hpp"

namespace fs = std::filesystem;
using namespace tactile;

namespace {

fs::path tmp_dir(const std::string& name) { return tactile::test::scratch_dir(name, "tactile-train-test"); }

// Four classes with simple, physically shaped patterns plus sensor-like noise: a growing uniform shift
// (translational slip), a growing twist (rotational slip), a constant dilation (stable), noise (noncontact).
dataset::Dataset synthetic(int per_class, uint64_t seed) {
  dataset::Dataset d;
  std::mt19937 rng(static_cast<uint32_t>(seed));
  std::normal_distribution<float> noise(0.f, 0.08f);
  std::uniform_real_distribution<float> u(0.5f, 1.5f), ang(0.f, 6.283f);
  const EventClass classes[] = {EventClass::TranslationalSlip, EventClass::RotationalSlip, EventClass::Stable,
                                EventClass::Noncontact};
  for (EventClass c : classes)
    for (int i = 0; i < per_class; ++i) {
      dataset::Sample s;
      s.label = c;
      s.object = "synthetic";
      const float a = u(rng), th = ang(rng);
      for (int t = 0; t < 30; ++t) {
        Field f(30, 30);
        const float k = static_cast<float>(t) / 29.f;
        for (int r = 0; r < 30; ++r)
          for (int q = 0; q < 30; ++q) {
            const float x = (static_cast<float>(q) - 14.5f) / 15.f, y = (static_cast<float>(r) - 14.5f) / 15.f;
            const float g = std::exp(-(x * x + y * y) * 2.f);
            float dx = 0, dy = 0;
            if (c == EventClass::TranslationalSlip) {
              dx = a * k * 2.f * std::cos(th) * g;
              dy = a * k * 2.f * std::sin(th) * g;
            } else if (c == EventClass::RotationalSlip) {
              dx = -a * k * 2.f * y * g;
              dy = a * k * 2.f * x * g;
            } else if (c == EventClass::Stable) {
              dx = a * x * g;
              dy = a * y * g;
            }
            f.x(r, q) = dx + noise(rng);
            f.y(r, q) = dy + noise(rng);
          }
        s.frames.push_back(std::move(f));
      }
      d.samples.push_back(std::move(s));
    }
  dataset::assign_validation_split(d.samples, seed, 0.2);
  return d;
}

train::TrainConfig small(const std::string& arch) {
  train::TrainConfig c;
  c.arch = arch;
  c.max_epochs = 4;
  c.patience = 10;
  c.progress = false;
  c.lr = 1e-3;  // a larger step than the paper's so a handful of epochs shows learning
  c.weight_decay = 1e-4;  // coupled L2 of 0.05 at this step size pulls a tiny net to the uniform guess
  c.seed = 5;
  if (arch == "lstm") c.hyper = {{"hidden", 32}, {"fc", 16}};
  if (arch == "pixelmotionnet") c.hyper = {{"encoder", 8}, {"hidden", 8}, {"decoder", 8}};
  return c;
}

// An augmentation switch (`flag`) on cfg: two runs with it on give the same weights `tensor` (deterministic), a
// run with it off other ones (it acts). Returns the run with it on and the run with it off.
std::pair<train::TrainResult, train::TrainResult> augmented_and_plain(const dataset::Dataset& data,
                                                                      train::TrainConfig cfg,
                                                                      bool train::TrainConfig::*flag,
                                                                      const std::string& tensor) {
  cfg.*flag = true;
  auto a = train::train(data, cfg);
  const auto b = train::train(data, cfg);
  EXPECT_EQ(a.model.tensors.at(tensor).data, b.model.tensors.at(tensor).data);
  cfg.*flag = false;
  auto c = train::train(data, cfg);
  EXPECT_NE(a.model.tensors.at(tensor).data, c.model.tensors.at(tensor).data);
  return {std::move(a), std::move(c)};
}

// The validation loss of a trained predictor as tactile::nn scores it: the MSE of the normalised future frames
// (stride 2, 5 horizons) over the validation windows, each predicted from the sensor-rate frames before them.
double library_future_mse(const nn::ModelFile& model, const dataset::Dataset& data) {
  const auto p = nn::make_predictor(model);
  const auto& in = model.spec.input;
  const int H = 5, stride = 2;
  double sum = 0;
  size_t n = 0;
  for (const auto* s : data.of_split(dataset::Split::Validation)) {
    const auto truth = dataset::resample(s->frames, stride);  // model frames, the newest H of them the future
    const auto out = p->predict_stream(std::span(s->frames).first(s->frames.size() - H * stride), H);
    for (int k = 0; k < H; ++k) {
      const Field& t = truth[truth.size() - static_cast<size_t>(H - k)];
      for (size_t c = 0; c < t.size(); ++c) {
        const double ex = (out[static_cast<size_t>(k)].dx[c] - t.dx[c]) / in.std[0];
        const double ey = (out[static_cast<size_t>(k)].dy[c] - t.dy[c]) / in.std[1];
        sum += ex * ex + ey * ey;
        n += 2;
      }
    }
  }
  return sum / static_cast<double>(n);
}

// Trains cfg for one epoch with checkpoints in a fresh folder `name`, then resumes it to cfg's epochs; cfg is
// left as the resuming run's configuration (checkpoints, resume on).
train::TrainResult one_epoch_then_resumed(const dataset::Dataset& data, train::TrainConfig& cfg,
                                          const std::string& name) {
  auto first = cfg;
  first.checkpoint_dir = tmp_dir(name);
  first.time_budget_s = 1e-9;  // stops after the first epoch; a budget stop must not count as early stopping
  EXPECT_EQ(train::train(data, first).history.size(), 1u);
  cfg = first;
  cfg.time_budget_s = 0;
  cfg.resume = true;
  return train::train(data, cfg);
}

}  // namespace

TEST(Train, LstmLossFallsAndModelClassifies) {
  const auto data = synthetic(40, 1);
  auto cfg = small("lstm");
  cfg.max_epochs = 12;
  const auto r = train::train(data, cfg);
  ASSERT_EQ(r.history.size(), 12u);
  EXPECT_LT(r.history.back().train_loss, 0.8 * r.history.front().train_loss) << train::history_csv(r.history);
  EXPECT_LT(r.history.back().val_loss, r.history.front().val_loss);
  // The exported model runs in the Eigen library; its validation accuracy matches training's measurement.
  auto clf = nn::make_classifier(r.model);
  int ok = 0, n = 0;
  for (const auto* s : data.of_split(dataset::Split::Validation)) {
    ok += clf->classify(dataset::resample(s->frames, 2)) == s->label;
    ++n;
  }
  const double best_acc = std::stod(r.model.spec.info.at("best_val_acc"));
  EXPECT_NEAR(static_cast<double>(ok) / n, best_acc, 1e-9);
  EXPECT_GT(best_acc, 0.5);  // chance is 0.25
}

TEST(Train, PixelMotionNetLossFalls) {
  const auto data = synthetic(16, 2);
  for (bool future_loss : {false, true}) {
    SCOPED_TRACE(future_loss ? "future-frame loss" : "all-frame loss");
    auto cfg = small("pixelmotionnet");
    cfg.max_epochs = 3;
    cfg.future_loss = future_loss;
    const auto r = train::train(data, cfg);
    EXPECT_LT(r.history.back().train_loss, r.history.front().train_loss);
    EXPECT_LT(r.history.back().val_loss, r.history.front().val_loss);
    EXPECT_EQ(r.model.spec.info.at("future_loss"), future_loss ? "1" : "0");
    auto p = nn::make_predictor(r.model);
    const auto w = dataset::resample(data.samples.front().frames, 2);
    EXPECT_EQ(p->predict(std::span(w).first(10), 5).size(), 5u);
  }
}

// PixelMotionNet `half_step` trains on sensor-rate windows split into model frames and the frames between them;
// the exported model, fed the same windows through tactile::nn's predict_stream, scores the validation loss
// training measured (the trainer's split and the library's resampling agree).
TEST(Train, HalfStepValidationLossIsWhatTheLibraryScores) {
  const auto data = synthetic(16, 4);
  auto cfg = small("pixelmotionnet");
  cfg.max_epochs = 2;
  cfg.future_loss = true;
  cfg.hyper["motion_input"] = 1;
  cfg.hyper["half_step"] = 1;
  cfg.horizon_weight_power = 2;  // weights the training loss only: validation stays the plain future MSE
  const auto r = train::train(data, cfg);
  EXPECT_EQ(r.model.tensors.at("enc.weight").shape[1], 6);
  EXPECT_LT(r.history.back().val_loss, r.history.front().val_loss);
  ASSERT_TRUE(nn::make_predictor(r.model)->reads_half_steps());
  EXPECT_NEAR(library_future_mse(r.model, data), std::stod(r.model.spec.info.at("best_val_loss")),
              1e-4 * std::stod(r.model.spec.info.at("best_val_loss")));
  cfg.stride = 3;
  EXPECT_THROW(train::train(data, cfg), InvalidInput);  // no frame half a step back
}

TEST(Train, HorizonWeightsChangeTheTrainingAndAreChecked) {
  const auto data = synthetic(12, 6);
  auto cfg = small("pixelmotionnet");
  cfg.max_epochs = 1;
  cfg.future_loss = true;
  const auto plain = train::train(data, cfg);
  cfg.horizon_weight_power = 2;
  const auto weighted = train::train(data, cfg);
  EXPECT_NE(plain.model.tensors.at("dec2.weight").data, weighted.model.tensors.at("dec2.weight").data);
  EXPECT_EQ(std::stod(weighted.model.spec.info.at("horizon_weight_power")), 2.0);
  cfg.future_loss = false;
  EXPECT_THROW(train::train(data, cfg), InvalidInput);  // weights apply to the future-frame loss
  cfg.future_loss = true;
  cfg.horizon_weight_power = -1;
  EXPECT_THROW(train::train(data, cfg), InvalidInput);
}

// mirror_average changes inference only: a run with it trains the same weights as one without (its validation
// is the single rollout's), and only the exported file carries the switch; with_inference_switches sets it on a
// trained model and refuses anything that would change what the weights compute.
TEST(Train, InferenceSwitchesLeaveTheTrainingAlone) {
  const auto data = synthetic(8, 7);
  auto cfg = small("pixelmotionnet");
  cfg.max_epochs = 1;
  const auto plain = train::train(data, cfg);
  cfg.hyper["mirror_average"] = 1;
  const auto avg = train::train(data, cfg);
  EXPECT_EQ(plain.model.tensors.at("dec2.weight").data, avg.model.tensors.at("dec2.weight").data);
  EXPECT_EQ(plain.history.front().val_loss, avg.history.front().val_loss);
  EXPECT_FALSE(plain.model.spec.flag("mirror_average"));
  EXPECT_TRUE(avg.model.spec.flag("mirror_average"));
  const auto set = train::with_inference_switches(plain.model, {{"mirror_average", 1}});
  EXPECT_TRUE(set.spec.flag("mirror_average"));
  EXPECT_EQ(set.tensors.at("dec2.weight").data, plain.model.tensors.at("dec2.weight").data);
  EXPECT_TRUE(nn::make_predictor(set)->spec().flag("mirror_average"));
  EXPECT_THROW(train::with_inference_switches(plain.model, {{"hidden", 4}}), InvalidInput);
  EXPECT_THROW(train::with_inference_switches(plain.model, {{"mirror_average", 2}}), InvalidInput);
  // A classifier has no use for it: refused before training, as on a trained classifier.
  auto clf_cfg = small("lstm");
  clf_cfg.max_epochs = 1;
  clf_cfg.hyper["mirror_average"] = 1;
  EXPECT_THROW(train::train(data, clf_cfg), InvalidInput);
}

TEST(Train, DeterministicAndResumable) {
  const auto data = synthetic(12, 3);
  auto cfg = small("lstm");
  cfg.max_epochs = 2;
  const auto a = train::train(data, cfg);
  const auto b = train::train(data, cfg);
  EXPECT_EQ(a.model.tensors.at("fc2.weight").data, b.model.tensors.at("fc2.weight").data);
  // One epoch, then resume for the second: the same history and weights as two epochs straight.
  auto c2 = cfg;
  const auto c = one_epoch_then_resumed(data, c2, "resume");
  ASSERT_EQ(c.history.size(), 2u);
  EXPECT_DOUBLE_EQ(c.history[1].train_loss, a.history[1].train_loss);
  EXPECT_EQ(c.model.tensors.at("lstm.weight_hh").data, a.model.tensors.at("lstm.weight_hh").data);
  // A checkpoint of another run is refused.
  auto c3 = c2;
  c3.seed = 99;
  EXPECT_THROW(train::train(data, c3), InvalidInput);
}

// --ema: validation, early stopping and the export see the moving average of the weights (the exported file
// scores the validation loss training reported, and differs from the plain run's weights); a resumed run keeps
// the average; a decay outside [0, 1) is refused.
TEST(Train, WeightAverageIsWhatValidatesAndExports) {
  const auto data = synthetic(12, 8);
  auto cfg = small("pixelmotionnet");
  cfg.max_epochs = 2;
  cfg.future_loss = true;
  const auto plain = train::train(data, cfg);
  cfg.ema = 0.9;
  const auto avg = train::train(data, cfg);
  EXPECT_NE(plain.model.tensors.at("dec2.weight").data, avg.model.tensors.at("dec2.weight").data);
  EXPECT_EQ(plain.history.front().train_loss, avg.history.front().train_loss);  // training itself is the same
  EXPECT_NE(plain.history.front().val_loss, avg.history.front().val_loss);
  EXPECT_LT(avg.history.back().val_loss, avg.history.front().val_loss);  // the average learns too
  const double best = std::stod(avg.model.spec.info.at("best_val_loss"));
  EXPECT_NEAR(library_future_mse(avg.model, data), best, 1e-4 * best);
  EXPECT_EQ(std::stod(avg.model.spec.info.at("ema")), 0.9);
  // Resumed after one epoch: the same average as two epochs straight.
  auto c2 = cfg;
  const auto resumed = one_epoch_then_resumed(data, c2, "resume-ema");
  EXPECT_EQ(resumed.model.tensors.at("dec2.weight").data, avg.model.tensors.at("dec2.weight").data);
  auto c3 = c2;
  c3.ema = 0;  // the checkpoint holds an average this run would drop
  EXPECT_THROW(train::train(data, c3), InvalidInput);
  for (double bad : {1.0, -0.1, std::nan("")}) {
    cfg.ema = bad;
    EXPECT_THROW(train::train(data, cfg), InvalidInput) << bad;
  }
}

TEST(Train, TimeBudgetStartsNoEpochThatWouldEndPastIt) {
  EXPECT_TRUE(train::another_epoch_fits(100, 50, 0)) << "no budget";
  EXPECT_TRUE(train::another_epoch_fits(100, 50, 150));
  EXPECT_FALSE(train::another_epoch_fits(101, 50, 150)) << "the next epoch would end at 151 s";
  EXPECT_FALSE(train::another_epoch_fits(160, 50, 150));
}

TEST(Train, MirrorAugmentationIsDeterministic) {
  const auto data = synthetic(12, 6);
  auto cfg = small("lstm");
  cfg.max_epochs = 2;
  const auto [a, c] = augmented_and_plain(data, cfg, &train::TrainConfig::mirror, "fc2.weight");
  EXPECT_EQ(a.model.spec.info.at("mirror"), "1");
  EXPECT_EQ(c.model.spec.info.at("mirror"), "0");
  EXPECT_TRUE(std::isfinite(a.history.back().train_loss));
}

TEST(Train, StridePhasesPickTheOtherFramesAndAreDeterministic) {
  // Frame t of the episode holds the value t everywhere: the windows say which frames they took.
  dataset::Sample s;
  s.object = "ramp";
  for (int t = 0; t < 30; ++t) {
    Field f(2, 2);
    std::fill(f.dx.begin(), f.dx.end(), static_cast<float>(t));
    s.frames.push_back(f);
  }
  const std::vector<const dataset::Sample*> one{&s};
  const auto first_of = [](const train::Windows& w, int64_t k) { return w.x[static_cast<size_t>(k * 2 * 4)]; };
  const auto p0 = train::make_windows(one, 2, 15), p1 = train::make_windows(one, 2, 15, 1);
  ASSERT_EQ(p0.t, 15);
  EXPECT_EQ(first_of(p0, 0), 1.f);   // the paper's phase: 1, 3, ..., 29
  EXPECT_EQ(first_of(p0, 14), 29.f);
  EXPECT_EQ(first_of(p1, 0), 0.f);   // the other: 0, 2, ..., 28
  EXPECT_EQ(first_of(p1, 14), 28.f);
  try {
    train::make_windows(one, 2, 16, 1);  // 29 frames at stride 2 give 15
    ADD_FAILURE() << "a window longer than the phase allows was made";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("phase 1"), std::string::npos) << e.what();
  }

  const auto data = synthetic(12, 7);
  auto cfg = small("pixelmotionnet");
  cfg.max_epochs = 2;
  const auto [a, c] = augmented_and_plain(data, cfg, &train::TrainConfig::phases, "dec2.weight");
  EXPECT_EQ(a.model.spec.info.at("phases"), "2");
  EXPECT_LT(a.history.back().val_loss, a.history.front().val_loss);
  EXPECT_EQ(c.model.spec.info.at("phases"), "1");
}

TEST(Train, RefusesDatasetWithoutValidation) {
  auto data = synthetic(4, 4);
  for (auto& s : data.samples) s.split = dataset::Split::Train;
  EXPECT_THROW(train::train(data, small("lstm")), InvalidInput);
}
