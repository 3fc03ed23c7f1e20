#pragma once
// Deterministic, field-filling sample values for any message type, for tests that compare what one side sent
// with what the other received. Every member gets a value derived from (seed, member path): strings of odd and
// even lengths, empty and non-empty sequences, full arrays, extreme and ordinary integers, non-trivial floats.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "tactile/typesys/typesys.hpp"

namespace tactile::test {

typesys::Value make_fixture(const typesys::StructType& type, uint64_t seed);

/// Path of the first difference between two values of the same type ("header.frame_id: 'ab' != 'abc'"), or
/// nullopt if they are equal.
std::optional<std::string> first_difference(const typesys::Value& a, const typesys::Value& b, const std::string& path = "");

/// Counts received samples that equal (good) or differ from (bad) the expected value, keeping the first
/// difference or decoding error for the report.
struct Tally {
  int good = 0;
  int bad = 0;
  std::string first_error;
  void check(const typesys::StructType& type, const typesys::Value& expected, std::span<const uint8_t> bytes);
};

}  // namespace tactile::test
