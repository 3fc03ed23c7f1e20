// Eigen inference (tactile::nn) against libtorch (tools/train nets) for every architecture, on random
// windows and on real FingerVision windows (../shared/data/fv_raspi), within 1e-4.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "tactile/core/error.hpp"
#include "tactile/dataset/csv.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/nn/nn.hpp"
#include "tactile/train/nets.hpp"

namespace fs = std::filesystem;
using namespace tactile;

namespace {

constexpr float kTol = 1e-4f;

std::vector<Field> random_window(std::mt19937& rng, int frames, float scale) {
  std::normal_distribution<float> n(0.f, scale);
  std::vector<Field> w;
  for (int t = 0; t < frames; ++t) {
    Field f(kFieldRows, kFieldCols);
    // A smooth moving blob plus noise, so convolutions see structure, not only noise.
    for (int r = 0; r < f.rows; ++r)
      for (int c = 0; c < f.cols; ++c) {
        const float g = std::exp(-((r - 15.f - t * 0.3f) * (r - 15.f - t * 0.3f) + (c - 12.f) * (c - 12.f)) / 40.f);
        f.x(r, c) = 3.f * scale * g + n(rng);
        f.y(r, c) = -2.f * scale * g + n(rng);
      }
    w.push_back(std::move(f));
  }
  return w;
}

// [1, T, 2, H, W], normalised with torch ops (independently of tactile::nn::normalise).
torch::Tensor to_tensor(std::span<const Field> w, const nn::InputSpec& in) {
  auto x = torch::empty({1, static_cast<int64_t>(w.size()), 2, in.rows, in.cols});
  for (size_t t = 0; t < w.size(); ++t) {
    x[0][static_cast<int64_t>(t)][0].copy_(torch::from_blob(const_cast<float*>(w[t].dx.data()), {in.rows, in.cols}));
    x[0][static_cast<int64_t>(t)][1].copy_(torch::from_blob(const_cast<float*>(w[t].dy.data()), {in.rows, in.cols}));
  }
  auto mean = torch::tensor({in.mean[0], in.mean[1]}).reshape({1, 1, 2, 1, 1});
  auto sd = torch::tensor({in.std[0], in.std[1]}).reshape({1, 1, 2, 1, 1});
  return (x - mean) / sd;
}

struct Built {
  std::shared_ptr<train::NetImpl> torch_net;
  nn::ModelFile file;
};

Built build(const std::string& arch, uint64_t seed, const std::map<std::string, int64_t>& hyper = {}) {
  torch::manual_seed(seed);
  auto spec = train::default_spec(arch);
  for (const auto& [k, v] : hyper) spec.hyper[k] = v;
  spec.input.mean[0] = 0.05f;
  spec.input.mean[1] = -0.02f;
  spec.input.std[0] = 0.7f;
  spec.input.std[1] = 0.9f;
  auto net = train::make_net(spec);
  net->eval();
  // Through the file format, as the services get it.
  auto file = nn::decode_model_file(nn::encode_model_file(train::export_model(*net)), arch);
  return {net, file};
}

float max_abs_diff(const std::vector<float>& a, const torch::Tensor& b) {
  auto bc = b.contiguous();
  EXPECT_EQ(static_cast<int64_t>(a.size()), bc.numel());
  float m = 0.f;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - bc.data_ptr<float>()[i]));
  return m;
}

void check_classifier(const std::string& arch, std::span<const Field> window, uint64_t seed) {
  auto [net, file] = build(arch, seed);
  auto clf = nn::make_classifier(file);
  torch::NoGradGuard ng;
  const int n = clf->input_frames();
  const auto last = window.subspan(window.size() - static_cast<size_t>(n));
  const auto ref = net->classify(to_tensor(last, file.spec.input))[0];
  const auto z = clf->logits(window);
  EXPECT_LT(max_abs_diff(z, ref), kTol) << arch;
  const auto p = clf->probabilities(window);
  EXPECT_LT(max_abs_diff(p, torch::softmax(ref, 0)), kTol) << arch;
  float s = 0;
  for (float v : p) s += v;
  EXPECT_NEAR(s, 1.f, 1e-5f);
  // The logits must depend on the input: a different window gives different scores.
  std::mt19937 rng(99);
  const auto other = random_window(rng, n, 1.f);
  EXPECT_GT(max_abs_diff(clf->logits(other), ref), 1e-6f) << arch;
}

void check_predictor(const std::string& arch, std::span<const Field> history, int horizons, uint64_t seed,
                     const std::map<std::string, int64_t>& hyper = {}) {
  auto [net, file] = build(arch, seed, hyper);
  auto pred = nn::make_predictor(file);
  torch::NoGradGuard ng;
  const auto& in = file.spec.input;
  const auto ref = net->predict(to_tensor(history, in), horizons)[0];  // [T-1+K, 2, H, W]
  const auto got = pred->predict(history, horizons);
  ASSERT_EQ(static_cast<int>(got.size()), horizons);
  float worst = 0.f;
  for (int k = 0; k < horizons; ++k) {
    const auto r = ref[static_cast<int64_t>(history.size()) - 1 + k];
    const auto rx = r[0] * in.std[0] + in.mean[0];
    const auto ry = r[1] * in.std[1] + in.mean[1];
    worst = std::max(worst, max_abs_diff(got[static_cast<size_t>(k)].dx, rx.flatten()));
    worst = std::max(worst, max_abs_diff(got[static_cast<size_t>(k)].dy, ry.flatten()));
  }
  EXPECT_LT(worst, kTol) << arch;
}

fs::path source_dir() { return std::getenv("TACTILE_SOURCE_DIR") ? std::getenv("TACTILE_SOURCE_DIR") : "."; }

// A real recording at the sensor's rate (30 Hz), or empty if the recordings are not there.
std::vector<Field> real_stream(const std::string& name) {
  fs::path dir = std::getenv("TACTILE_FV_RASPI") != nullptr ? fs::path(std::getenv("TACTILE_FV_RASPI"))
                                                            : source_dir() / ".." / "shared" / "data" / "fv_raspi";
  if (!fs::exists(dir / name)) return {};
  return dataset::read_authors_csv(dir / name);
}

std::vector<Field> real_window(const std::string& name) {
  const auto s = real_stream(name);
  return s.empty() ? s : dataset::resample(s, 2);
}

const char* kClassifiers[] = {"lstm", "convlstm", "cnn_lstm"};
const char* kPredictors[] = {"pixelmotionnet", "prednet", "convlstm_predictor"};

}  // namespace

TEST(Parity, ClassifiersOnRandomWindows) {
  torch::set_num_threads(1);
  std::mt19937 rng(1);
  for (const char* a : kClassifiers)
    for (uint64_t seed : {1u, 2u}) check_classifier(a, random_window(rng, 15, 1.5f), seed);
}

TEST(Parity, PredictorsOnRandomWindows) {
  torch::set_num_threads(1);
  std::mt19937 rng(2);
  for (const char* a : kPredictors) {
    check_predictor(a, random_window(rng, 10, 1.5f), 5, 3);
    check_predictor(a, random_window(rng, 1, 0.5f), 3, 4);  // a single history frame
  }
  // PixelMotionNet whose encoder also reads the frame-to-frame step (`--hyper motion_input=1`).
  check_predictor("pixelmotionnet", random_window(rng, 10, 1.5f), 5, 5, {{"motion_input", 1}});
  check_predictor("pixelmotionnet", random_window(rng, 1, 0.5f), 3, 6, {{"motion_input", 1}});
  // The mean of the four mirror images' rollouts (`mirror_average`), for any predictor.
  for (const char* a : kPredictors)
    check_predictor(a, random_window(rng, 10, 1.5f), 5, 9, {{"mirror_average", 1}});
  // ... and with the global context LSTM (`--hyper global=N`).
  check_predictor("pixelmotionnet", random_window(rng, 10, 1.5f), 5, 7, {{"motion_input", 1}, {"global", 6}});
  check_predictor("pixelmotionnet", random_window(rng, 2, 0.5f), 4, 8, {{"global", 5}});
}

TEST(Parity, MotionInputChangesThePredictionAndIsChecked) {
  torch::set_num_threads(1);
  std::mt19937 rng(3);
  const auto w = random_window(rng, 10, 1.5f);
  auto [net, file] = build("pixelmotionnet", 9, {{"motion_input", 1}});
  EXPECT_EQ(file.tensors.at("enc.weight").shape[1], 4);  // x and x - prev
  const auto pred = nn::make_predictor(file);
  // The step input matters: the same last frame after a different history step predicts differently.
  auto still = w;
  still[8] = still[9];
  const auto a = pred->predict(w, 1)[0].dx, b = pred->predict(still, 1)[0].dx;
  float diff = 0.f;
  for (size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::abs(a[i] - b[i]));
  EXPECT_GT(diff, 1e-6f);
  auto bad = file;
  bad.spec.hyper["motion_input"] = 2;
  EXPECT_THROW(nn::make_predictor(bad), InvalidInput);
}

// PixelMotionNet `half_step`: torch reads the sensor-rate window split as the trainer splits it (model frames
// 0, 2, ...; mids 1, 3, ...); tactile::nn resamples the same stream itself in predict_stream.
TEST(Parity, HalfStepReadsTheFramesBetweenAndMatches) {
  torch::set_num_threads(1);
  std::mt19937 rng(4);
  const int n_in = 10, horizons = 5;
  const auto stream = random_window(rng, 2 * (n_in - 1) + 1 + 3, 1.5f);  // 3 older frames the model must not read
  auto [net, file] = build("pixelmotionnet", 11, {{"motion_input", 1}, {"half_step", 1}, {"global", 4}});
  file.spec.input.stride = 2;
  file.spec.input.n_in = n_in;
  EXPECT_EQ(file.tensors.at("enc.weight").shape[1], 6);  // x, x - prev, x - mid
  const auto pred = nn::make_predictor(file);
  ASSERT_TRUE(pred->reads_half_steps());
  torch::NoGradGuard ng;
  const auto x = to_tensor(std::span(stream).last(2 * (n_in - 1) + 1), file.spec.input);
  const auto frames = x.slice(1, 0, x.size(1), 2), mids = x.slice(1, 1, x.size(1), 2);
  ASSERT_EQ(frames.size(1), n_in);
  ASSERT_EQ(mids.size(1), n_in - 1);
  const auto ref = net->predict(frames, horizons, mids)[0];
  const auto got = pred->predict_stream(stream, horizons);
  ASSERT_EQ(static_cast<int>(got.size()), horizons);
  const auto& in = file.spec.input;
  float worst = 0.f;
  for (int k = 0; k < horizons; ++k) {
    const auto r = ref[n_in - 1 + k];
    worst = std::max(worst, max_abs_diff(got[static_cast<size_t>(k)].dx, (r[0] * in.std[0] + in.mean[0]).flatten()));
    worst = std::max(worst, max_abs_diff(got[static_cast<size_t>(k)].dy, (r[1] * in.std[1] + in.mean[1]).flatten()));
  }
  EXPECT_LT(worst, kTol);
  // The frames between matter: the same model frames with other frames between predict differently.
  auto other = stream;
  other[other.size() - 2] = other[other.size() - 1];
  const auto a = got[0].dx, b = pred->predict_stream(other, 1)[0].dx;
  float diff = 0.f;
  for (size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::abs(a[i] - b[i]));
  EXPECT_GT(diff, 1e-6f);
  // Without the frames between (model-rate history only) the midpoints stand in, as in torch without mids.
  const auto hist = nn::resample_stream(stream, 2, n_in);
  const auto ref2 = net->predict(frames, 1)[0][n_in - 1];
  EXPECT_LT(max_abs_diff(pred->predict(hist, 1)[0].dx, (ref2[0] * in.std[0] + in.mean[0]).flatten()), kTol);
  // Misaligned frames between, and an odd stride, are refused.
  EXPECT_THROW(pred->predict(hist, std::span(hist).first(3), 1), InvalidInput);
  auto odd = file;
  odd.spec.input.stride = 3;
  EXPECT_THROW(nn::make_predictor(odd), InvalidInput);
}

TEST(Parity, MirrorAverageIsTheMeanOfTheFourMirroredRollouts) {
  std::mt19937 rng(5);
  const auto w = random_window(rng, 10, 1.5f);
  // A mirror negates one component and is its own inverse.
  const Field m = nn::mirrored(w[3], true, false);
  EXPECT_FLOAT_EQ(m.x(2, 0), -w[3].x(2, kFieldCols - 1));
  EXPECT_FLOAT_EQ(m.y(2, 0), w[3].y(2, kFieldCols - 1));
  const Field t = nn::mirrored(w[3], false, true);
  EXPECT_FLOAT_EQ(t.y(0, 4), -w[3].y(kFieldRows - 1, 4));
  EXPECT_EQ(nn::mirrored(nn::mirrored(w[3], true, true), true, true), w[3]);
  Field bad = w[0];
  bad.dx.pop_back();
  EXPECT_THROW(nn::mirrored(bad, true, false), InvalidInput);

  auto [net, file] = build("pixelmotionnet", 12, {{"motion_input", 1}});
  const auto plain = nn::make_predictor(file);
  auto avg_file = file;
  avg_file.spec.hyper["mirror_average"] = 1;
  const auto avg = nn::make_predictor(avg_file);
  std::vector<Field> sum;
  for (int k = 0; k < 4; ++k) {
    std::vector<Field> h;
    for (const auto& f : w) h.push_back(nn::mirrored(f, k & 1, k & 2));
    const auto out = plain->predict(h, 2);
    for (size_t j = 0; j < out.size(); ++j) {
      const Field back = nn::mirrored(out[j], k & 1, k & 2);
      if (sum.size() <= j) sum.push_back(back);
      else
        for (size_t c = 0; c < back.size(); ++c) sum[j].dx[c] += back.dx[c], sum[j].dy[c] += back.dy[c];
    }
  }
  const auto got = avg->predict(w, 2);
  float worst = 0.f, diff = 0.f;
  const auto one = plain->predict(w, 2);
  for (size_t j = 0; j < 2; ++j)
    for (size_t c = 0; c < got[j].size(); ++c) {
      worst = std::max(worst, std::abs(got[j].dx[c] - 0.25f * sum[j].dx[c]));
      diff = std::max(diff, std::abs(got[j].dx[c] - one[j].dx[c]));
    }
  EXPECT_LT(worst, 1e-5f);
  EXPECT_GT(diff, 1e-5f);  // the average is not the plain rollout
}

TEST(Parity, AllModelsOnRealWindows) {
  torch::set_num_threads(1);
  const auto w = real_window("1_0.csv.gz");
  if (w.empty()) GTEST_SKIP() << "no fv_raspi recordings";
  ASSERT_EQ(w.size(), 15u);
  for (const char* a : kClassifiers) check_classifier(a, w, 5);
  for (const char* a : kPredictors) check_predictor(a, std::span(w).first(10), 5, 6);
}

// The shipped predictor files (models/*.tnn, with whatever switches they carry: half_step, global,
// mirror_average) on a real recording: torch with the file's weights against tactile::nn's predict_stream.
TEST(Parity, ShippedPredictorsOnARealRecording) {
  torch::set_num_threads(1);
  const auto stream = real_stream("1_0.csv.gz");
  if (stream.empty()) GTEST_SKIP() << "no fv_raspi recordings";
  int checked = 0;
  for (const char* a : kPredictors) {
    const fs::path path = source_dir() / "models" / (std::string(a) + ".tnn");
    if (!fs::exists(path)) continue;
    const nn::ModelFile file = nn::read_model_file(path);
    auto net = train::make_net(file.spec);
    train::import_weights(*net, file);
    net->eval();
    const auto pred = nn::make_predictor(file);
    const auto& in = file.spec.input;
    const int n = in.n_in, s = in.stride, horizons = 5;
    ASSERT_GE(static_cast<int>(stream.size()), s * (n - 1) + 1) << a;
    const auto span = std::span(stream).last(static_cast<size_t>(s * (n - 1) + 1));  // what the history covers
    const auto x = to_tensor(span, in);
    torch::NoGradGuard ng;
    const auto frames = x.slice(1, 0, x.size(1), s);
    const auto mids = pred->reads_half_steps() ? x.slice(1, s / 2, x.size(1), s) : torch::Tensor();
    const auto ref = net->predict(frames, horizons, mids)[0];
    const auto got = pred->predict_stream(span, horizons);
    ASSERT_EQ(static_cast<int>(got.size()), horizons);
    float worst = 0.f;
    for (int k = 0; k < horizons; ++k) {
      const auto r = ref[n - 1 + k];
      worst = std::max(worst, max_abs_diff(got[static_cast<size_t>(k)].dx, (r[0] * in.std[0] + in.mean[0]).flatten()));
      worst = std::max(worst, max_abs_diff(got[static_cast<size_t>(k)].dy, (r[1] * in.std[1] + in.mean[1]).flatten()));
    }
    EXPECT_LT(worst, kTol) << path;
    ++checked;
  }
  EXPECT_EQ(checked, 3) << "models/ should hold the three shipped predictors";
}

TEST(Parity, ImportWeightsRoundTrips) {
  auto [net, file] = build("pixelmotionnet", 7);
  torch::manual_seed(8);
  auto other = train::make_net(file.spec);
  train::import_weights(*other, file);
  const auto again = train::export_model(*other);
  ASSERT_EQ(again.tensors.size(), file.tensors.size());
  for (const auto& [k, t] : file.tensors) EXPECT_EQ(again.tensors.at(k).data, t.data) << k;
}
