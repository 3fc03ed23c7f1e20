// The model file format and the loader's checks (no torch needed).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "scratch.hpp"
#include "tactile/core/error.hpp"
#include "tactile/nn/nn.hpp"

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::nn;

namespace {

fs::path tmp_dir(const std::string& name) { return tactile::test::scratch_dir(name, "tactile-nn-test"); }

Tensor random_tensor(std::vector<int64_t> shape, std::mt19937& rng) {
  Tensor t;
  t.shape = std::move(shape);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  t.data.resize(static_cast<size_t>(t.numel()));
  for (auto& v : t.data) v = u(rng);
  return t;
}

// A small LSTM classifier built by hand: hidden 8, fc 4.
ModelFile small_lstm() {
  std::mt19937 rng(3);
  ModelFile m;
  m.spec.arch = "lstm";
  m.spec.hyper = {{"hidden", 8}, {"fc", 4}};
  for (auto n : kEventNames) m.spec.classes.emplace_back(n);
  m.spec.input.n_in = 3;
  m.spec.info = {{"note", "test"}};
  m.tensors["lstm.weight_ih"] = random_tensor({32, 1800}, rng);
  m.tensors["lstm.weight_hh"] = random_tensor({32, 8}, rng);
  m.tensors["lstm.bias_ih"] = random_tensor({32}, rng);
  m.tensors["lstm.bias_hh"] = random_tensor({32}, rng);
  m.tensors["fc1.weight"] = random_tensor({4, 8}, rng);
  m.tensors["fc1.bias"] = random_tensor({4}, rng);
  m.tensors["fc2.weight"] = random_tensor({7, 4}, rng);
  m.tensors["fc2.bias"] = random_tensor({7}, rng);
  return m;
}

std::vector<Field> window(int n) {
  std::vector<Field> w;
  for (int t = 0; t < n; ++t) {
    Field f(30, 30);
    for (size_t k = 0; k < f.size(); ++k) f.dx[k] = 0.01f * static_cast<float>((k + t) % 17);
    w.push_back(f);
  }
  return w;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "<no error>";
}

}  // namespace

TEST(ModelFile, RoundTrip) {
  const auto dir = tmp_dir("rt");
  const ModelFile m = small_lstm();
  write_model_file(dir / "m.tnn", m);
  EXPECT_FALSE(fs::exists(dir / "m.tnn.partial"));
  const ModelFile r = read_model_file(dir / "m.tnn");
  EXPECT_EQ(r.spec.arch, m.spec.arch);
  EXPECT_EQ(r.spec.hyper, m.spec.hyper);
  EXPECT_EQ(r.spec.input, m.spec.input);
  EXPECT_EQ(r.spec.classes, m.spec.classes);
  EXPECT_EQ(r.spec.info, m.spec.info);
  ASSERT_EQ(r.tensors.size(), m.tensors.size());
  for (const auto& [k, t] : m.tensors) {
    EXPECT_EQ(r.tensors.at(k).shape, t.shape);
    EXPECT_EQ(r.tensors.at(k).data, t.data);
  }
  auto clf = load_classifier(dir / "m.tnn");
  const auto p = clf->probabilities(window(5));
  ASSERT_EQ(p.size(), 7u);
}

TEST(ModelFile, EveryTruncationIsRejected) {
  const std::string b = encode_model_file(small_lstm());
  for (size_t n = 0; n < b.size(); n += (n < 200 || n > b.size() - 200) ? 1 : 4099) {
    const std::string what = error_of([&] { decode_model_file(b.substr(0, n), "cut.tnn"); });
    EXPECT_NE(what, "<no error>") << "cut at " << n;
    EXPECT_NE(what.find("cut.tnn"), std::string::npos) << what;
  }
}

TEST(ModelFile, EveryCorruptionIsRejected) {
  const std::string b = encode_model_file(small_lstm());
  for (size_t pos = 0; pos < b.size(); pos += (pos < 400 ? 1 : 1009)) {
    std::string c = b;
    c[pos] = static_cast<char>(c[pos] ^ 0x10);
    EXPECT_NE(error_of([&] { decode_model_file(c, "x.tnn"); }), "<no error>") << "flip at " << pos;
  }
  EXPECT_NE(error_of([&] { decode_model_file("not a model", "x"); }).find("not a tactile model"), std::string::npos);
  EXPECT_THROW(read_model_file("/nonexistent/model.tnn"), IoError);
}

TEST(ModelFile, MismatchesAreNamed) {
  ModelFile m = small_lstm();
  m.tensors["fc1.weight"] = Tensor{{4, 9}, std::vector<float>(36, 0.f)};
  std::string e = error_of([&] { make_classifier(m); });
  EXPECT_NE(e.find("fc1.weight"), std::string::npos) << e;
  EXPECT_NE(e.find("[4,9]"), std::string::npos) << e;

  m = small_lstm();
  m.tensors.erase("lstm.bias_hh");
  e = error_of([&] { make_classifier(m); });
  EXPECT_NE(e.find("lstm.bias_hh"), std::string::npos) << e;

  m = small_lstm();
  std::swap(m.spec.classes[0], m.spec.classes[1]);
  e = error_of([&] { make_classifier(m); });
  EXPECT_NE(e.find("rotational_slip"), std::string::npos) << e;

  m = small_lstm();
  m.spec.hyper.erase("fc");
  e = error_of([&] { make_classifier(m); });
  EXPECT_NE(e.find("'fc'"), std::string::npos) << e;

  m = small_lstm();
  EXPECT_NE(error_of([&] { make_predictor(m); }).find("not a predictor"), std::string::npos);
  m.spec.arch = "transformer";
  EXPECT_NE(error_of([&] { make_classifier(m); }).find("transformer"), std::string::npos);

  m = small_lstm();
  m.spec.input.std[1] = 0.f;
  EXPECT_NE(error_of([&] { decode_model_file(encode_model_file(m), "z"); }).find("normalisation"), std::string::npos);
}

TEST(ModelFile, FutureVersionIsRejectedClearly) {
  std::string b = encode_model_file(small_lstm());
  b[8] = 2;  // version; the checksum is then wrong too, but the version is checked first
  EXPECT_NE(error_of([&] { decode_model_file(b, "v"); }).find("version 2"), std::string::npos);
}

TEST(Classifier, RejectsBadInput) {
  auto clf = make_classifier(small_lstm());
  EXPECT_NE(error_of([&] { clf->probabilities(window(2)); }).find("needs 3"), std::string::npos);
  auto w = window(3);
  w[1] = Field(20, 20);
  EXPECT_NE(error_of([&] { clf->probabilities(w); }).find("20x20"), std::string::npos);
  w = window(3);
  w[2].dy[5] = std::numeric_limits<float>::infinity();
  EXPECT_NE(error_of([&] { clf->probabilities(w); }).find("non-finite"), std::string::npos);
}

TEST(Classifier, UsesTheLastFramesAndIsDeterministic) {
  auto clf = make_classifier(small_lstm());
  auto w = window(6);
  const auto a = clf->logits(w);
  EXPECT_EQ(clf->logits(w), a);
  w[0].dx[0] = 100.f;  // outside the last 3 frames: no effect
  EXPECT_EQ(clf->logits(w), a);
  w[5].dx[0] = 100.f;
  EXPECT_NE(clf->logits(w), a);
}

TEST(Resample, StreamKeepsNewestAndLimitsCount) {
  std::vector<Field> s;
  for (int i = 0; i < 30; ++i) {
    Field f(1, 1);
    f.dx[0] = static_cast<float>(i);
    s.push_back(f);
  }
  const auto r = resample_stream(s, 2, 12);
  ASSERT_EQ(r.size(), 12u);
  EXPECT_EQ(r.back().dx[0], 29.f);
  EXPECT_EQ(r.front().dx[0], 7.f);
  EXPECT_EQ(resample_stream(std::span(s).first(3), 2, 12).size(), 2u);
}

TEST(ModelSpec, SwitchesAndOptionalSizes) {
  nn::ModelSpec s;
  s.arch = "pixelmotionnet";
  s.hyper = {{"hidden", 16}, {"global", 0}, {"half_step", 1}, {"bad_switch", 2}, {"neg", -3}};
  EXPECT_EQ(s.size("hidden"), 16);
  EXPECT_THROW(s.size("absent"), InvalidInput);
  EXPECT_EQ(s.optional_size("absent"), 0);  // off
  EXPECT_EQ(s.optional_size("global"), 0);  // 0: off
  EXPECT_EQ(s.optional_size("hidden"), 16);
  EXPECT_THROW(s.optional_size("neg"), InvalidInput);
  EXPECT_TRUE(s.flag("half_step"));
  EXPECT_FALSE(s.flag("absent"));
  EXPECT_THROW(s.flag("bad_switch"), InvalidInput);
}
