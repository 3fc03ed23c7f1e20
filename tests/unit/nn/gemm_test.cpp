// The convolutions' matrix product (common/nn/src/gemm.hpp): the AVX2 + FMA kernel equals Eigen's product to float
// rounding on the networks' shapes and on shapes that exercise every remainder (rows mod 6, columns mod 16 and 8).
#include <gtest/gtest.h>

#include <random>

#include "gemm.hpp"
#include "tactile/core/error.hpp"

using namespace tactile::nn::detail;

namespace {

Mat random_mat(Eigen::Index r, Eigen::Index c, std::mt19937& rng) {
  std::normal_distribution<float> d(0.f, 1.f);
  Mat m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(rng);
  return m;
}

}  // namespace

TEST(Gemm, PortableIsEigensProductPlusBias) {
  std::mt19937 rng(1);
  const Mat w = random_mat(5, 7, rng), x = random_mat(7, 9, rng);
  const Vec b = random_mat(5, 1, rng).col(0);
  Mat out;
  gemm_bias(w, x, b, out, Isa::Portable);
  const Mat want = (w * x).colwise() + b;
  EXPECT_TRUE(out.isApprox(want, 1e-6f));
}

TEST(Gemm, Avx2AgreesWithPortable) {
  if (best_isa() != Isa::Avx2) GTEST_SKIP() << "this CPU has no AVX2 + FMA (or TACTILE_SIMD=portable)";
  std::mt19937 rng(2);
  // The networks' convolutions (PixelMotionNet 16/16/16, half_step: enc, cell, dec1, dec2) and odd shapes.
  const int shapes[][3] = {{16, 54, 900}, {64, 288, 225}, {16, 288, 900}, {2, 144, 900}, {1, 1, 1}, {7, 13, 31},
                           {6, 5, 16}, {11, 9, 8}, {13, 40, 47}, {3, 2, 17}};
  for (const auto& s : shapes) {
    SCOPED_TRACE(testing::Message() << s[0] << " x " << s[1] << " x " << s[2]);
    const Mat w = random_mat(s[0], s[1], rng), x = random_mat(s[1], s[2], rng);
    const Vec b = random_mat(s[0], 1, rng).col(0);
    Mat fast, ref;
    gemm_bias(w, x, b, fast, Isa::Avx2);
    gemm_bias(w, x, b, ref, Isa::Portable);
    ASSERT_EQ(fast.rows(), ref.rows());
    ASSERT_EQ(fast.cols(), ref.cols());
    // Sums of K products of unit normals: rounding grows with sqrt(K) times the magnitude.
    const float tol = 1e-5f * std::sqrt(static_cast<float>(s[1])) * (1.f + ref.cwiseAbs().maxCoeff());
    EXPECT_LE((fast - ref).cwiseAbs().maxCoeff(), tol);
  }
}

// Where the kernel would fault (no AVX2 / FMA, or TACTILE_SIMD=portable: the ctest entry nn_gemm_portable_test runs
// this program so), asking for it by name is an error, not an illegal instruction.
TEST(Gemm, Avx2IsRefusedWhereItWouldFault) {
  if (best_isa() == Isa::Avx2) GTEST_SKIP() << "this CPU runs AVX2 + FMA (nn_gemm_portable_test checks the refusal)";
  Mat out;
  EXPECT_THROW(gemm_bias(Mat::Zero(2, 3), Mat::Zero(3, 5), Vec::Zero(2), out, Isa::Avx2), tactile::InvalidInput);
}

TEST(Gemm, MismatchedShapesAreAClearError) {
  Mat out;
  EXPECT_THROW(gemm_bias(Mat::Zero(2, 3), Mat::Zero(4, 5), Vec::Zero(2), out), tactile::InvalidInput);
  EXPECT_THROW(gemm_bias(Mat::Zero(2, 3), Mat::Zero(3, 5), Vec::Zero(3), out), tactile::InvalidInput);
}
