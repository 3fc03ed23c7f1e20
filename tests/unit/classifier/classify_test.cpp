// tactile::inference::classify / window_for / model_label on a small random-weight LSTM (tactile::nn API).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include <stdlib.h>
#include <unistd.h>

#include "tactile/core/error.hpp"
#include "tactile/inference/classify.hpp"
#include "test_models.hpp"

using namespace tactile;
using namespace tactile::inference;

namespace {
constexpr int64_t kPeriod = 33'333'333;
constexpr int64_t kT0 = 1'700'000'000'000'000'000;
}  // namespace

TEST(Classify, WindowForTakesStrideFramesAndGridFromTheModel) {
  auto m = test::random_lstm(1, 9, 8, 4, 20, 24, 3);
  WindowConfig base;
  base.max_gap_s = 0.5;
  const WindowConfig w = window_for(m.spec, base);
  EXPECT_EQ(w.stride, 3);
  EXPECT_EQ(w.frames, 9);
  EXPECT_EQ(w.rows, 20);
  EXPECT_EQ(w.cols, 24);
  EXPECT_EQ(w.max_gap_s, 0.5);
  m.spec.input.stride = 0;
  EXPECT_THROW(window_for(m.spec, base), InvalidInput);
}

TEST(Classify, DecisionIsTheModelOnTheLastNInFrames) {
  const auto file = test::random_lstm(7);
  const auto model = nn::make_classifier(file);
  EventStream stream(window_for(file.spec, {}), 2);
  int decisions = 0;
  std::vector<Field> all;
  for (int n = 0; n < 60; ++n) {
    all.push_back(test::synthetic_field(n, 5));
    auto step = stream.push(all.back(), kT0 + n * kPeriod);
    if (!step.window) continue;
    const Decision d = classify(*model, *step.window);
    const auto expect_frames = nn::resample_stream(all, 2, 12);
    const auto p = model->probabilities(expect_frames);
    for (size_t c = 0; c < 7; ++c) EXPECT_FLOAT_EQ(d.probabilities[c], p[c]);
    EXPECT_NEAR(std::accumulate(d.probabilities.begin(), d.probabilities.end(), 0.f), 1.f, 1e-5);
    EXPECT_EQ(d.event, model->classify(expect_frames));
    EXPECT_EQ(d.window_end_ns, kT0 + n * kPeriod);
    EXPECT_EQ(d.window_start_ns, kT0 + (n - 22) * kPeriod);
    EXPECT_EQ(d.interpolated, 0);
    EXPECT_GE(d.forward_ns, 0);
    ++decisions;
  }
  EXPECT_EQ(decisions, 19);  // fields 22, 24, ..., 58
}

TEST(Classify, SameFieldsGiveTheSameDecisions) {
  const auto file = test::random_lstm(11);
  const auto model = nn::make_classifier(file);
  auto run = [&] {
    EventStream stream(window_for(file.spec, {}), 2);
    std::vector<std::pair<int, std::array<float, 7>>> out;
    for (int n = 0; n < 80; ++n) {
      if (n == 40) continue;  // a missing field: interpolated the same way each time
      auto step = stream.push(test::synthetic_field(n, 2), kT0 + n * kPeriod);
      if (step.window) {
        const Decision d = classify(*model, *step.window);
        out.emplace_back(static_cast<int>(d.event), d.probabilities);
      }
    }
    return out;
  };
  const auto a = run();
  const auto b = run();
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST(Classify, ShortWindowIsRejected) {
  const auto model = nn::make_classifier(test::random_lstm(1));
  Sampled s;
  s.frames.assign(5, Field(30, 30));
  s.stamps_ns.assign(5, 0);
  try {
    classify(*model, s);
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("window has 5 frames"), std::string::npos) << e.what();
  }
}

TEST(Classify, ModelLabelNamesFileAndContent) {
  const auto dir = std::filesystem::temp_directory_path() / ("infer-label-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  nn::write_model_file(dir / "lstm.tnn", test::random_lstm(1));
  nn::write_model_file(dir / "other.tnn", test::random_lstm(2));
  const std::string a = model_label(dir / "lstm.tnn");
  EXPECT_EQ(a.rfind("lstm@", 0), 0u) << a;
  EXPECT_EQ(a.size(), 5u + 8u);
  EXPECT_EQ(a, model_label(dir / "lstm.tnn"));
  EXPECT_NE(a.substr(5), model_label(dir / "other.tnn").substr(6));
  EXPECT_THROW(model_label(dir / "missing.tnn"), IoError);
  std::filesystem::remove_all(dir);
}

TEST(Classify, ResolveModelPathFallsBackToTactileModelsDir) {
  const auto dir = std::filesystem::temp_directory_path() / ("infer-resolve-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  nn::write_model_file(dir / "lstm.tnn", test::random_lstm(1));
  EXPECT_EQ(resolve_model_path(dir / "lstm.tnn", "classifier"), dir / "lstm.tnn");
  ::setenv("TACTILE_MODELS_DIR", dir.c_str(), 1);
  EXPECT_EQ(resolve_model_path("no/such/place/lstm.tnn", "classifier"), dir / "lstm.tnn");
  try {
    resolve_model_path("models/other.tnn", "predictor");
    FAIL() << "no error";
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("predictor model 'models/other.tnn' or '" + (dir / "other.tnn").string() + "'"), std::string::npos) << m;
  }
  ::unsetenv("TACTILE_MODELS_DIR");
  try {
    resolve_model_path("models/other.tnn", "classifier");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("$TACTILE_MODELS_DIR is not set"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
