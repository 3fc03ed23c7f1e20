#pragma once
// splitmix64: a fast, well-mixed 64-bit hash of a 64-bit value, for deriving independent seeds.
#include <cstdint>

namespace tactile {

constexpr uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace tactile
