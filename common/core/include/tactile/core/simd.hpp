#pragma once
// The instruction set of the hand-written kernels (the tracker's detector, the networks' convolutions): the
// portable code, or on x86-64 CPUs that have them AVX2 + FMA, picked once per process. TACTILE_SIMD=portable in
// the environment forces the portable code (for comparisons and for machines where it must be the same everywhere).

namespace tactile {

enum class Isa { Portable, Avx2 };

/// The best instruction set this CPU runs (Avx2 needs AVX2 and FMA, in an x86-64 GCC or Clang build), decided once.
Isa best_isa();
/// "portable" or "avx2+fma".
const char* isa_name(Isa isa);

}  // namespace tactile
