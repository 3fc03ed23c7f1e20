#include "gemm.hpp"

#include "tactile/core/error.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TACTILE_NN_X86_DISPATCH 1
#include <immintrin.h>
#endif

namespace tactile::nn::detail {
namespace {

#ifdef TACTILE_NN_X86_DISPATCH
// Rows r0 .. r0 + R of out (R <= 6) over all N columns, 16 columns (two vectors) at a time: 2R accumulators, each
// step of k broadcasts R weights and loads two 8-column pieces of x's row k. Intrinsics only inside (nothing
// inline from a library is instantiated here with AVX2 enabled).
template <int R>
__attribute__((target("avx2,fma"))) void rows_avx2(const float* w, long K, const float* x, long ldx, long N,
                                                    const float* b, float* out) {
  long j = 0;
  for (; j + 16 <= N; j += 16) {
    __m256 acc0[R], acc1[R];
    for (int r = 0; r < R; ++r) acc0[r] = acc1[r] = _mm256_set1_ps(b[r]);
    const float* xk = x + j;
    for (long k = 0; k < K; ++k, xk += ldx) {
      const __m256 x0 = _mm256_loadu_ps(xk), x1 = _mm256_loadu_ps(xk + 8);
      for (int r = 0; r < R; ++r) {
        const __m256 wr = _mm256_broadcast_ss(w + r * K + k);
        acc0[r] = _mm256_fmadd_ps(wr, x0, acc0[r]);
        acc1[r] = _mm256_fmadd_ps(wr, x1, acc1[r]);
      }
    }
    for (int r = 0; r < R; ++r) {
      _mm256_storeu_ps(out + r * N + j, acc0[r]);
      _mm256_storeu_ps(out + r * N + j + 8, acc1[r]);
    }
  }
  for (; j + 8 <= N; j += 8) {
    __m256 acc[R];
    for (int r = 0; r < R; ++r) acc[r] = _mm256_set1_ps(b[r]);
    const float* xk = x + j;
    for (long k = 0; k < K; ++k, xk += ldx) {
      const __m256 x0 = _mm256_loadu_ps(xk);
      for (int r = 0; r < R; ++r) acc[r] = _mm256_fmadd_ps(_mm256_broadcast_ss(w + r * K + k), x0, acc[r]);
    }
    for (int r = 0; r < R; ++r) _mm256_storeu_ps(out + r * N + j, acc[r]);
  }
  for (; j < N; ++j)
    for (int r = 0; r < R; ++r) {
      float s = b[r];
      for (long k = 0; k < K; ++k) s += w[r * K + k] * x[k * ldx + j];
      out[r * N + j] = s;
    }
}

__attribute__((target("avx2,fma"))) void gemm_bias_avx2(const float* w, long M, long K, const float* x, long ldx,
                                                        long N, const float* b, float* out) {
  long i = 0;
  for (; i + 6 <= M; i += 6) rows_avx2<6>(w + i * K, K, x, ldx, N, b + i, out + i * N);
  switch (M - i) {
    case 5: rows_avx2<5>(w + i * K, K, x, ldx, N, b + i, out + i * N); break;
    case 4: rows_avx2<4>(w + i * K, K, x, ldx, N, b + i, out + i * N); break;
    case 3: rows_avx2<3>(w + i * K, K, x, ldx, N, b + i, out + i * N); break;
    case 2: rows_avx2<2>(w + i * K, K, x, ldx, N, b + i, out + i * N); break;
    case 1: rows_avx2<1>(w + i * K, K, x, ldx, N, b + i, out + i * N); break;
    default: break;
  }
}
#endif

}  // namespace

void gemm_bias(const Mat& w, const Eigen::Ref<const Mat>& x, const Vec& b, Mat& out, Isa isa) {
  if (w.cols() != x.rows() || b.size() != w.rows())
    throw InvalidInput("gemm_bias: [" + std::to_string(w.rows()) + " x " + std::to_string(w.cols()) + "] times [" +
                       std::to_string(x.rows()) + " x " + std::to_string(x.cols()) + "] plus " +
                       std::to_string(b.size()) + " biases");
  if (isa == Isa::Avx2 && best_isa() != Isa::Avx2)  // asked for by name where it would fault
    throw InvalidInput("gemm_bias: AVX2 + FMA asked for, but this CPU or build does not run it (or TACTILE_SIMD=portable)");
#ifdef TACTILE_NN_X86_DISPATCH
  if (isa == Isa::Avx2) {
    out.resize(w.rows(), x.cols());
    gemm_bias_avx2(w.data(), w.rows(), w.cols(), x.data(), x.outerStride(), x.cols(), b.data(), out.data());
    return;
  }
#endif
  out.noalias() = w * x;
  out.colwise() += b;
}

}  // namespace tactile::nn::detail
