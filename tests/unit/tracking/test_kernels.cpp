// The tracker's private numeric kernels against independent implementations: the normal-equation products
// of the disc fit (portable and AVX2 versions against a double-precision sum), and the small Cholesky solver
// and its condition number against Eigen.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "../../../common/tracking/src/kernels.hpp"
#include "../../../common/tracking/src/small_solve.hpp"

using namespace tactile::tracking::detail;

namespace {

// Columns of np floats (the last kColumnPad - (n % kColumnPad) zero, as the fit pads them).
std::vector<std::vector<float>> random_columns(int count, size_t n, size_t np, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 3.f);
  std::vector<std::vector<float>> c(static_cast<size_t>(count), std::vector<float>(np, 0.f));
  for (auto& col : c)
    for (size_t k = 0; k < n; ++k) col[k] = g(rng);
  return c;
}

std::vector<double> reference_products(const std::vector<std::vector<float>>& c, int m) {
  std::vector<double> out;
  const auto dot = [&](int a, int b) {
    double s = 0;
    for (size_t k = 0; k < c[0].size(); ++k) s += static_cast<double>(c[a][k]) * c[b][k];
    return s;
  };
  for (int i = 0; i < m; ++i)
    for (int q = 0; q <= i; ++q) out.push_back(dot(i, q));
  for (int q = 0; q < m; ++q) out.push_back(dot(m, q));
  return out;
}

void expect_products(Isa isa, int m, size_t n) {
  const size_t np = (n + kColumnPad - 1) / kColumnPad * kColumnPad;
  const auto c = random_columns(m + 1, n, np, static_cast<uint32_t>(17 * m + n));
  std::vector<const float*> ptr;
  for (const auto& col : c) ptr.push_back(col.data());
  const auto want = reference_products(c, m);
  std::vector<float> got(want.size(), -1e30f);
  normal_products(ptr.data(), m, np, got.data(), isa);
  for (size_t e = 0; e < want.size(); ++e) {
    // float sums of n terms of size ~9: rounding ~ n * 9 * 1e-7 relative to the sum of |terms|
    EXPECT_NEAR(got[e], want[e], 1e-4 * (1.0 + std::abs(want[e])) + 1e-5 * static_cast<double>(n) * 9.0)
        << isa_name(isa) << " m " << m << " n " << n << " entry " << e;
  }
}

}  // namespace

TEST(Kernels, NormalProductsMatchADoublePrecisionSum) {
  for (int m : {1, 4, 5, 9})
    for (size_t n : {size_t{1}, size_t{7}, size_t{8}, size_t{113}, size_t{317}}) expect_products(Isa::Portable, m, n);
}

TEST(Kernels, Avx2ProductsMatchThePortableOnes) {
  if (best_isa() != Isa::Avx2) GTEST_SKIP() << "this CPU has no AVX2 + FMA (or TACTILE_SIMD=portable)";
  for (int m : {1, 4, 5, 9})
    for (size_t n : {size_t{1}, size_t{7}, size_t{8}, size_t{113}, size_t{317}}) expect_products(Isa::Avx2, m, n);
}

TEST(Kernels, CholeskySolvesLikeEigen) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 6, 20> x;
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 20; ++k) x(i, k) = g(rng) * (1 + i);
    const Eigen::Matrix<double, 6, 6> a = x * x.transpose();
    Eigen::Matrix<double, 6, 1> b;
    for (int i = 0; i < 6; ++i) b(i) = g(rng);
    double h[6][6], rhs[6];
    for (int i = 0; i < 6; ++i) {
      rhs[i] = b(i);
      for (int j = 0; j < 6; ++j) h[i][j] = a(i, j);
    }
    Cholesky<6> c;
    ASSERT_TRUE(c.factor(h));
    c.solve(rhs);
    const Eigen::Matrix<double, 6, 1> want = a.ldlt().solve(b);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(rhs[i], want(i), 1e-9 * (1 + std::abs(want(i))));
    // The exact 1-norm condition number; Eigen's is an estimate of it from below (|A^-1|_1 estimated).
    const Eigen::Matrix<double, 6, 6> inv = a.inverse();
    const double exact = 1.0 / (a.cwiseAbs().colwise().sum().maxCoeff() * inv.cwiseAbs().colwise().sum().maxCoeff());
    EXPECT_NEAR(c.rcond_1(h), exact, 1e-9 * exact);
    EXPECT_LE(exact, a.ldlt().rcond() * (1 + 1e-9));
  }
}

TEST(Kernels, CholeskyRejectsSingularAndIndefiniteMatrices) {
  double singular[3][3] = {{1, 2, 3}, {2, 4, 6}, {3, 6, 9}};
  Cholesky<3> c;
  EXPECT_FALSE(c.factor(singular));
  double indefinite[2][2] = {{1, 0}, {0, -1}};
  Cholesky<2> d;
  EXPECT_FALSE(d.factor(indefinite));
  double nan_matrix[2][2] = {{std::nan(""), 0}, {0, 1}};
  EXPECT_FALSE(d.factor(nan_matrix));
  double x[2] = {1, 1};
  EXPECT_FALSE(cholesky_solve(indefinite, x));
  // Nearly singular: factors, and the condition number says so.
  double near[2][2] = {{1, 1}, {1, 1 + 1e-7}};
  ASSERT_TRUE(d.factor(near));
  EXPECT_LT(d.rcond_1(near), 1e-6);
}

TEST(Kernels, MaskedSumsAreExactInBothVersions) {
  // A 40x40 image, runs of a 21-pixel-wide disc (two runs per row, the second partly masked), read about the centre.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> px(0, 255), wt(-16384, 16383);
  std::vector<uint8_t> img(40 * 40);
  for (auto& v : img) v = static_cast<uint8_t>(px(rng));
  std::vector<Run16> runs;
  std::vector<int16_t> w, mask;
  int32_t s0 = 0, ss0 = 0, sw0 = 0;  // directly
  for (int dy = -10; dy <= 10; ++dy) {
    const int half = static_cast<int>(std::sqrt(100.0 - dy * dy));
    for (int x0 = -half; x0 <= half; x0 += 16) {
      runs.push_back({dy, x0});
      for (int l = 0; l < 16; ++l) {
        const bool in = x0 + l <= half;
        const auto wl = static_cast<int16_t>(in ? wt(rng) : 0);
        w.push_back(wl);
        mask.push_back(in ? int16_t{-1} : int16_t{0});
        if (!in) continue;
        const int32_t v = img[static_cast<size_t>((20 + dy) * 40 + 20 + x0 + l)];
        s0 += v;
        ss0 += v * v;
        sw0 += wl * v;
      }
    }
  }
  const uint8_t* centre = img.data() + 20 * 40 + 20;
  int32_t s = 0, ss = 0, sw = 0;
  masked_sums16(centre, 40, runs.data(), runs.size(), w.data(), mask.data(), s, ss, sw, Isa::Portable);
  EXPECT_EQ(s, s0);
  EXPECT_EQ(ss, ss0);
  EXPECT_EQ(sw, sw0);
  if (best_isa() != Isa::Avx2) GTEST_SKIP() << "this CPU has no AVX2 + FMA (or TACTILE_SIMD=portable)";
  s = ss = sw = 0;
  masked_sums16(centre, 40, runs.data(), runs.size(), w.data(), mask.data(), s, ss, sw, Isa::Avx2);
  EXPECT_EQ(s, s0);
  EXPECT_EQ(ss, ss0);
  EXPECT_EQ(sw, sw0);
}
