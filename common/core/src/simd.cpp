#include "tactile/core/simd.hpp"

#include <cstdlib>
#include <cstring>

namespace tactile {
namespace {

Isa detect_isa() {
  if (const char* v = std::getenv("TACTILE_SIMD"); v && std::strcmp(v, "portable") == 0) return Isa::Portable;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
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

}  // namespace tactile
