#include "kernels.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <opencv2/core/hal/intrin.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TACTILE_X86_DISPATCH 1
#include <immintrin.h>
#endif

namespace tactile::tracking::detail {

namespace {

// The products row by row, four columns at a time: dot4(ci, c0, c1, c2, c3, sums) writes the dot products of ci
// with c0..c3 (columns past the last are clamped to it and their products dropped).
template <class Dot4>
void products(const float* const* columns, int m, float* out, Dot4 dot4) {
  int e = 0;
  for (int i = 0; i <= m; ++i) {
    const int last = i == m ? m - 1 : i;  // row m: the residual against the m Jacobian columns
    for (int q = 0; q <= last; q += 4) {
      float sums[4];
      dot4(columns[i], columns[std::min(q, m)], columns[std::min(q + 1, m)], columns[std::min(q + 2, m)],
           columns[std::min(q + 3, m)], sums);
      for (int l = 0; l < 4 && q + l <= last; ++l) out[e++] = sums[l];
    }
  }
}

void dot4_portable(const float* ci, const float* c0, const float* c1, const float* c2, const float* c3, size_t np,
                   float* sums) {
#if CV_SIMD128
  using namespace cv;
  v_float32x4 s0 = v_setzero_f32(), s1 = v_setzero_f32(), s2 = v_setzero_f32(), s3 = v_setzero_f32();
  for (size_t k = 0; k < np; k += 4) {
    const v_float32x4 x = v_load(ci + k);
    s0 = v_muladd(x, v_load(c0 + k), s0);
    s1 = v_muladd(x, v_load(c1 + k), s1);
    s2 = v_muladd(x, v_load(c2 + k), s2);
    s3 = v_muladd(x, v_load(c3 + k), s3);
  }
  v_store(sums, v_reduce_sum4(s0, s1, s2, s3));
#else
  std::fill(sums, sums + 4, 0.f);
  for (size_t k = 0; k < np; ++k) {
    sums[0] += ci[k] * c0[k];
    sums[1] += ci[k] * c1[k];
    sums[2] += ci[k] * c2[k];
    sums[3] += ci[k] * c3[k];
  }
#endif
}

#ifdef TACTILE_X86_DISPATCH
__attribute__((target("avx2,fma"))) inline float hsum(__m256 v) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

__attribute__((target("avx2,fma"))) void dot4_avx2(const float* ci, const float* c0, const float* c1,
                                                    const float* c2, const float* c3, size_t np, float* sums) {
  __m256 s0 = _mm256_setzero_ps(), s1 = _mm256_setzero_ps(), s2 = _mm256_setzero_ps(), s3 = _mm256_setzero_ps();
  for (size_t k = 0; k < np; k += 8) {
    const __m256 x = _mm256_loadu_ps(ci + k);
    s0 = _mm256_fmadd_ps(x, _mm256_loadu_ps(c0 + k), s0);
    s1 = _mm256_fmadd_ps(x, _mm256_loadu_ps(c1 + k), s1);
    s2 = _mm256_fmadd_ps(x, _mm256_loadu_ps(c2 + k), s2);
    s3 = _mm256_fmadd_ps(x, _mm256_loadu_ps(c3 + k), s3);
  }
  sums[0] = hsum(s0);
  sums[1] = hsum(s1);
  sums[2] = hsum(s2);
  sums[3] = hsum(s3);
}
#endif

Isa detect_isa() {
  if (const char* v = std::getenv("TACTILE_SIMD"); v && std::strcmp(v, "portable") == 0) return Isa::Portable;
#ifdef TACTILE_X86_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Isa::Avx2;
#endif
  return Isa::Portable;
}

}  // namespace

Isa best_isa() {
  static const Isa isa = detect_isa();
  return isa;
}

const char* isa_name(Isa isa) { return isa == Isa::Avx2 ? "avx2+fma" : "portable"; }

void normal_products(const float* const* columns, int m, size_t np, float* out, Isa isa) {
  const auto with = [&](auto dot4) {
    products(columns, m, out, [&](const float* ci, const float* c0, const float* c1, const float* c2,
                                  const float* c3, float* sums) { dot4(ci, c0, c1, c2, c3, np, sums); });
  };
#ifdef TACTILE_X86_DISPATCH
  if (isa == Isa::Avx2) return with(dot4_avx2);
#endif
  (void)isa;
  with(dot4_portable);
}

}  // namespace tactile::tracking::detail
