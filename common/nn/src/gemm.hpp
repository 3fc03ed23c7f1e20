#pragma once
// The convolutions' matrix product with a run-time choice of instruction set: Eigen's product (portable; SSE2 in
// this build's x86-64 baseline, 4 lanes) and, on x86-64 CPUs that have them, an AVX2 + FMA kernel (8 lanes, fused
// multiply-add), picked once per process. The two agree to float rounding (the sums are taken in another order).
// TACTILE_SIMD=portable in the environment forces Eigen's. Private to tactile::nn;
// tests/unit/nn/gemm_test.cpp checks the two against each other and tests/bench/nn compares their speed.
#include "layers.hpp"
#include "tactile/core/simd.hpp"

namespace tactile::nn::detail {

// The instruction set, picked once per process (tactile/core/simd.hpp, shared with the tracker's kernels).
using tactile::best_isa;
using tactile::Isa;
using tactile::isa_name;

/// out = w x + b, b added to every column: w [M, K], x [K, N], b [M]; out is resized to [M, N].
void gemm_bias(const Mat& w, const Eigen::Ref<const Mat>& x, const Vec& b, Mat& out, Isa isa = best_isa());

}  // namespace tactile::nn::detail
