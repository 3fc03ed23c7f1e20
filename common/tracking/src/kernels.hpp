// The detector's innermost loop with a run-time choice of instruction set: the portable version (OpenCV's
// universal intrinsics, 4 lanes: SSE2 on x86-64, NEON on ARM) and, on x86-64 CPUs that have them, AVX2 + FMA
// (8 lanes, fused multiply-add), picked once per process. The results agree to float rounding (the sums are
// taken in another order). Private to tactile::tracking; tests/unit/tracking/test_kernels.cpp checks the two
// against each other. Two more hot functions (the disc fit's pixel loop and the tracker's local quadratic fit)
// are compiled twice with GCC's target_clones, default and x86-64-v3 (AVX2, FMA), the loader picking by CPU.
// Both mechanisms stay out of non-x86 and non-GCC builds, which get the portable code.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tactile/core/simd.hpp"

namespace tactile::tracking::detail {

// The instruction set, picked once per process (tactile/core/simd.hpp; TACTILE_SIMD=portable forces the portable).
using tactile::best_isa;
using tactile::Isa;
using tactile::isa_name;

/// Columns must be padded to this many floats (zeros in the padding).
constexpr size_t kColumnPad = 8;

/// Normal equations of a least-squares step from m + 1 columns of `np` floats each (np a multiple of
/// kColumnPad): the first m are the weighted Jacobian's, the last the weighted residual. Writes the lower
/// triangle of J^T J row by row (m (m + 1) / 2 entries) followed by J^T r (m entries).
void normal_products(const float* const* columns, int m, size_t np, float* out, Isa isa);

/// A run of 16 pixels of a template, dy rows and dx columns from its centre.
struct Run16 {
  int dy = 0, dx = 0;
};

/// Sums over a template's pixels laid out as runs of 16: s = sum v, ss = sum v^2, sw = sum w v (v: the image's
/// pixels where mask is -1, w: the int16 weights, 0 where mask is 0), exact integer arithmetic (the two versions
/// agree exactly). Reads 16 bytes at centre + dy step + dx per run: the caller keeps them inside the image.
void masked_sums16(const uint8_t* centre, std::ptrdiff_t step, const Run16* runs, size_t n, const int16_t* weights,
                   const int16_t* mask, int32_t& s, int32_t& ss, int32_t& sw, Isa isa);

}  // namespace tactile::tracking::detail
