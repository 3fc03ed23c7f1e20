// tactile::inference::Forecaster: the cascade of a predictor rollout and classification of the windows that end
// in the predicted fields, on small random-weight models (tactile::nn API).
#include <gtest/gtest.h>

#include "../classifier/test_models.hpp"
#include "tactile/core/error.hpp"
#include "tactile/inference/classify.hpp"
#include "tactile/inference/forecast.hpp"

using namespace tactile;
using namespace tactile::inference;

namespace {
constexpr int64_t kPeriod = 33'333'333;
constexpr int64_t kT0 = 1'700'000'000'000'000'000;

Sampled observed_window(int frames, int newest, uint32_t seed = 4, int stride = 2) {
  WindowConfig c{.stride = stride, .frames = frames, .rows = 30, .cols = 30};
  EventWindow w(c);
  for (int n = 0; n <= newest; ++n) w.push(test::synthetic_field(n, seed), kT0 + n * kPeriod);
  return w.sample();
}
}  // namespace

TEST(Forecaster, PredictsFromTheLastNInAndClassifiesWindowsEndingInThePredictions) {
  std::shared_ptr<const nn::Predictor> pred = nn::make_predictor(test::random_pixelmotionnet(3, 10));
  std::shared_ptr<const nn::Classifier> clf = nn::make_classifier(test::random_lstm(5, 12));
  const Forecaster f(pred, clf, 4);
  EXPECT_EQ(f.history_frames(), 12);
  const WindowConfig wc = f.window_config({});
  EXPECT_EQ(wc.frames, 12);
  EXPECT_EQ(wc.stride, 2);

  const Sampled obs = observed_window(12, 40);
  const int64_t step = 2 * kPeriod;
  const ForecastResult r = f.run(obs, step);
  ASSERT_EQ(r.predicted.size(), 4u);
  const std::vector<Field> history(obs.frames.end() - 10, obs.frames.end());
  const auto expect = pred->predict(history, 4);
  for (size_t h = 0; h < 4; ++h) {
    EXPECT_EQ(r.predicted[h], expect[h]) << h;
    EXPECT_EQ(r.stamps_ns[h], kT0 + 40 * kPeriod + static_cast<int64_t>(h + 1) * step);
  }
  ASSERT_EQ(r.classes.size(), 4u);
  for (size_t h = 0; h < 4; ++h) {
    // The classifier window of horizon h+1: the last 12 - (h+1) observed frames, then predictions 1..h+1.
    std::vector<Field> win(obs.frames.end() - static_cast<std::ptrdiff_t>(12 - (h + 1)), obs.frames.end());
    for (size_t k = 0; k <= h; ++k) win.push_back(expect[k]);
    ASSERT_EQ(win.size(), 12u);
    const auto p = clf->probabilities(win);
    for (size_t c = 0; c < 7; ++c) EXPECT_FLOAT_EQ(r.probabilities[h][c], p[c]) << h << " " << c;
    EXPECT_EQ(r.classes[h], clf->classify(win));
  }
  EXPECT_GT(r.predict_ns, 0);
}

// A predictor that reads the frames half a model step back (PixelMotionNet `half_step`) gets a window at the
// sensor's rate; it predicts from all of it, the classifier windows hold the model-rate frames only.
TEST(Forecaster, AHalfStepPredictorReadsTheSensorRateWindow) {
  auto file = test::random_pixelmotionnet(3, 10);
  file.spec.hyper["half_step"] = 1;
  std::mt19937 rng(9);
  file.tensors["enc.weight"] = test::random_tensor({4, 4, 3, 3}, rng, 0.2f);  // x and x - mid
  std::shared_ptr<const nn::Predictor> pred = nn::make_predictor(file);
  std::shared_ptr<const nn::Classifier> clf = nn::make_classifier(test::random_lstm(5, 12));
  const Forecaster f(pred, clf, 3);
  EXPECT_EQ(f.history_frames(), 12);
  EXPECT_EQ(f.window_frames(), 23);
  const WindowConfig wc = f.window_config({});
  EXPECT_EQ(wc.stride, 1);
  EXPECT_EQ(wc.frames, 23);
  EXPECT_EQ(f.step_ns(wc), 2 * kPeriod);  // predictions are still model steps apart

  const Sampled obs = observed_window(23, 40, 4, 1);
  const ForecastResult r = f.run(obs, f.step_ns(wc));
  const auto expect = pred->predict_stream(obs.frames, 3);
  ASSERT_EQ(r.predicted.size(), 3u);
  for (size_t h = 0; h < 3; ++h) {
    EXPECT_EQ(r.predicted[h], expect[h]) << h;
    EXPECT_EQ(r.stamps_ns[h], kT0 + 40 * kPeriod + static_cast<int64_t>(h + 1) * 2 * kPeriod);
  }
  // Horizon 1's classifier window: the 11 newest model-rate frames (every other one back from the newest), then
  // prediction 1.
  std::vector<Field> win;
  for (int k = 10; k >= 0; --k) win.push_back(obs.frames[obs.frames.size() - 1 - 2 * static_cast<size_t>(k)]);
  win.push_back(expect[0]);
  const auto p = clf->probabilities(win);
  for (size_t c = 0; c < 7; ++c) EXPECT_FLOAT_EQ(r.probabilities[0][c], p[c]) << c;
  // A model-rate window is too short for it.
  EXPECT_THROW(f.run(observed_window(12, 40), f.step_ns(wc)), InvalidInput);
}

TEST(Forecaster, WithoutClassifierOnlyPredicts) {
  std::shared_ptr<const nn::Predictor> pred = nn::make_predictor(test::random_pixelmotionnet(3, 6));
  const Forecaster f(pred, nullptr, 2);
  EXPECT_EQ(f.history_frames(), 6);
  const ForecastResult r = f.run(observed_window(6, 30), 2 * kPeriod);
  EXPECT_EQ(r.predicted.size(), 2u);
  EXPECT_TRUE(r.classes.empty());
  EXPECT_TRUE(r.probabilities.empty());
}

TEST(Forecaster, HistoryIsTheLongerOfTheTwoModels) {
  std::shared_ptr<const nn::Predictor> pred = nn::make_predictor(test::random_pixelmotionnet(3, 14));
  std::shared_ptr<const nn::Classifier> clf = nn::make_classifier(test::random_lstm(5, 12));
  const Forecaster f(pred, clf, 3);
  EXPECT_EQ(f.history_frames(), 14);
  const ForecastResult r = f.run(observed_window(14, 40), 2 * kPeriod);
  EXPECT_EQ(r.classes.size(), 3u);
  EXPECT_THROW(f.run(observed_window(12, 40), 2 * kPeriod), InvalidInput);
}

TEST(Forecaster, ModelsMustAgreeOnStrideAndGrid) {
  std::shared_ptr<const nn::Predictor> pred = nn::make_predictor(test::random_pixelmotionnet(3, 10));
  std::shared_ptr<const nn::Classifier> stride3 = nn::make_classifier(test::random_lstm(5, 12, 8, 4, 30, 30, 3));
  std::shared_ptr<const nn::Classifier> grid20 = nn::make_classifier(test::random_lstm(5, 12, 8, 4, 20, 20));
  try {
    Forecaster f(pred, stride3, 3);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("stride 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Forecaster(pred, grid20, 3), InvalidInput);
  EXPECT_THROW(Forecaster(pred, nullptr, 0), InvalidInput);
  EXPECT_THROW(Forecaster(nullptr, nullptr, 3), InvalidInput);
}

TEST(Forecaster, TrainedHorizons) {
  auto m = test::random_pixelmotionnet(1, 10, 4, 30, 30, 2, 7);
  EXPECT_EQ(trained_horizons(m.spec), 7);
  m.spec.hyper.erase("horizons");
  EXPECT_EQ(trained_horizons(m.spec), 5);
  EXPECT_EQ(trained_horizons(m.spec, 3), 3);
}

TEST(Forecaster, Deterministic) {
  std::shared_ptr<const nn::Predictor> pred = nn::make_predictor(test::random_pixelmotionnet(9, 10));
  std::shared_ptr<const nn::Classifier> clf = nn::make_classifier(test::random_lstm(9, 12));
  const Forecaster f(pred, clf, 5);
  const Sampled obs = observed_window(12, 50, 8);
  const ForecastResult a = f.run(obs, 2 * kPeriod);
  const ForecastResult b = f.run(obs, 2 * kPeriod);
  EXPECT_EQ(a.predicted, b.predicted);
  EXPECT_EQ(a.probabilities, b.probabilities);
}
