#include "kernels.hpp"

#include <algorithm>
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

void masked_sums16_portable(const uint8_t* centre, std::ptrdiff_t step, const Run16* runs, size_t n,
                            const int16_t* weights, const int16_t* mask, int32_t& s, int32_t& ss, int32_t& sw) {
  s = ss = sw = 0;
  for (size_t r = 0; r < n; ++r) {
    const uint8_t* p = centre + runs[r].dy * step + runs[r].dx;
    for (int l = 0; l < 16; ++l) {
      if (!mask[16 * r + static_cast<size_t>(l)]) continue;
      const int32_t v = p[l];
      s += v;
      ss += v * v;
      sw += static_cast<int32_t>(weights[16 * r + static_cast<size_t>(l)]) * v;
    }
  }
}

#ifdef TACTILE_X86_DISPATCH
__attribute__((target("avx2,fma"))) int32_t hsum_epi32(__m256i v) {
  const __m128i a = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  const __m128i b = _mm_add_epi32(a, _mm_shuffle_epi32(a, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtsi128_si32(_mm_add_epi32(b, _mm_shuffle_epi32(b, _MM_SHUFFLE(2, 3, 0, 1))));
}

__attribute__((target("avx2,fma"))) void masked_sums16_avx2(const uint8_t* centre, std::ptrdiff_t step,
                                                             const Run16* runs, size_t n, const int16_t* weights,
                                                             const int16_t* mask, int32_t& s, int32_t& ss,
                                                             int32_t& sw) {
  const __m256i ones = _mm256_set1_epi16(1);
  __m256i vs = _mm256_setzero_si256(), vss = _mm256_setzero_si256(), vsw = _mm256_setzero_si256();
  for (size_t r = 0; r < n; ++r) {
    const uint8_t* p = centre + runs[r].dy * step + runs[r].dx;
    const __m256i v = _mm256_and_si256(
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))),
        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mask + 16 * r)));
    vs = _mm256_add_epi32(vs, _mm256_madd_epi16(v, ones));
    vss = _mm256_add_epi32(vss, _mm256_madd_epi16(v, v));
    vsw = _mm256_add_epi32(vsw, _mm256_madd_epi16(v, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(weights + 16 * r))));
  }
  s = hsum_epi32(vs);
  ss = hsum_epi32(vss);
  sw = hsum_epi32(vsw);
}
#endif

}  // namespace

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

void masked_sums16(const uint8_t* centre, std::ptrdiff_t step, const Run16* runs, size_t n, const int16_t* weights,
                   const int16_t* mask, int32_t& s, int32_t& ss, int32_t& sw, Isa isa) {
#ifdef TACTILE_X86_DISPATCH
  if (isa == Isa::Avx2) return masked_sums16_avx2(centre, step, runs, n, weights, mask, s, ss, sw);
#endif
  (void)isa;
  masked_sums16_portable(centre, step, runs, n, weights, mask, s, ss, sw);
}

}  // namespace tactile::tracking::detail
