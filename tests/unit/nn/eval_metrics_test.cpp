#include "tactile/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace tactile;

namespace {
Field random_field(uint32_t seed, float scale) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, scale);
  Field f(30, 30);
  for (auto& v : f.dx) v = n(rng);
  for (auto& v : f.dy) v = n(rng);
  return f;
}
}  // namespace

TEST(EvalMetrics, ScoresFromConfusion) {
  // 2 classes present of 3: class 0: 8 right 2 wrong; class 1: 5 right; class 2 absent.
  std::vector<std::vector<int>> cm = {{8, 2, 0}, {0, 5, 0}, {0, 0, 0}};
  const auto s = eval::scores(cm);
  EXPECT_EQ(s.windows, 15);
  EXPECT_NEAR(s.accuracy, 13.0 / 15.0, 1e-12);
  EXPECT_NEAR(s.macro_recall, (0.8 + 1.0) / 2, 1e-12);
  EXPECT_NEAR(s.macro_precision, (1.0 + 5.0 / 7.0) / 2, 1e-12);
  const double f0 = 2 * 1.0 * 0.8 / 1.8, f1 = 2 * (5.0 / 7.0) / (5.0 / 7.0 + 1.0);
  EXPECT_NEAR(s.macro_f1, (f0 + f1) / 2, 1e-12);
}

TEST(EvalMetrics, MseAndSsim) {
  const Field a = random_field(1, 1.f);
  EXPECT_DOUBLE_EQ(eval::mse(a, a), 0.0);
  EXPECT_NEAR(eval::ssim(a, a, 8.0), 1.0, 1e-9);
  Field b = a;
  for (auto& v : b.dx) v += 0.5f;
  for (auto& v : b.dy) v += 0.5f;
  EXPECT_NEAR(eval::mse(a, b), 0.25, 1e-6);
  EXPECT_LT(eval::ssim(a, b, 8.0), 1.0);
  // More noise, lower SSIM; SSIM is symmetric.
  auto noisy = [&](float scale) {
    Field c = a;
    const Field n = random_field(2, scale);
    for (size_t k = 0; k < c.size(); ++k) c.dx[k] += n.dx[k], c.dy[k] += n.dy[k];
    return c;
  };
  const double s_small = eval::ssim(a, noisy(0.2f), 8.0), s_large = eval::ssim(a, noisy(1.f), 8.0);
  EXPECT_GT(s_small, 0.9);
  EXPECT_LT(s_large, s_small);
  EXPECT_NEAR(eval::ssim(a, noisy(1.f), 8.0), eval::ssim(noisy(1.f), a, 8.0), 1e-12);
  const auto ms = eval::mean_std({1.0, 3.0});
  EXPECT_DOUBLE_EQ(ms.mean, 2.0);
  EXPECT_DOUBLE_EQ(ms.std, 1.0);
}
