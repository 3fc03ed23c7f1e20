#pragma once
// Random values of any type, for round-trip and cross-implementation tests: strings of odd and even
// lengths (including empty), sequences empty and not, every integer width at its extremes now and then.
#include <limits>
#include <random>

#include "tactile/typesys/value.hpp"

namespace tactile::typesys::test {

class RandomValues {
 public:
  explicit RandomValues(std::uint32_t seed, std::size_t max_sequence = 6) : rng_(seed), max_seq_(max_sequence) {}

  Value of(const StructType& type) {
    Value::Struct s;
    s.type = &type;
    for (const Member& m : type.members()) s.fields.push_back(member(m));
    return Value(std::move(s));
  }

  Value member(const Member& m) {
    if (m.collection == Collection::kSingle) return element(m.element);
    std::size_t n = m.collection == Collection::kArray ? m.length : pick(0, max_seq_);
    if (m.collection == Collection::kSequence && m.length) n = std::min<std::size_t>(n, m.length);
    const bool bytes = m.element.kind == ElementType::Kind::kPrimitive &&
                       (m.element.primitive == Primitive::kUInt8 || m.element.primitive == Primitive::kOctet ||
                        m.element.primitive == Primitive::kChar);
    if (bytes) {
      Value::Bytes b(n);
      for (auto& x : b) x = static_cast<std::uint8_t>(pick(0, 255));
      return Value(std::move(b));
    }
    Value::List l;
    for (std::size_t i = 0; i < n; ++i) l.push_back(element(m.element));
    return Value(std::move(l));
  }

  Value element(const ElementType& e) {
    switch (e.kind) {
      case ElementType::Kind::kStruct:
        return of(*e.struct_type);
      case ElementType::Kind::kString: {
        std::size_t n = pick(0, 13);
        if (e.string_bound) n = std::min<std::size_t>(n, e.string_bound);
        std::string s;
        for (std::size_t i = 0; i < n; ++i) s += static_cast<char>(pick(' ', '~'));
        return Value(s);
      }
      case ElementType::Kind::kPrimitive:
        return primitive(e.primitive);
    }
    return Value();
  }

  Value primitive(Primitive p) {
    const bool extreme = pick(0, 4) == 0;
    switch (p) {
      case Primitive::kBool:
        return Value(pick(0, 1) == 1);
      case Primitive::kFloat32:
        return Value(static_cast<double>(static_cast<float>(real())));
      case Primitive::kFloat64:
        return Value(real());
      default:
        break;
    }
    const std::size_t bits = primitive_size(p) * 8;
    if (is_signed_integer(p)) {
      const std::int64_t hi =
          bits == 64 ? std::numeric_limits<std::int64_t>::max() : (std::int64_t{1} << (bits - 1)) - 1;
      if (extreme) return Value(pick(0, 1) ? hi : -hi - 1);
      return Value(std::uniform_int_distribution<std::int64_t>(-hi - 1, hi)(rng_));
    }
    const std::uint64_t hi = bits == 64 ? std::numeric_limits<std::uint64_t>::max() : (std::uint64_t{1} << bits) - 1;
    if (extreme) return Value(pick(0, 1) ? hi : std::uint64_t{0});
    return Value(std::uniform_int_distribution<std::uint64_t>(0, hi)(rng_));
  }

  std::size_t pick(std::size_t lo, std::size_t hi) { return std::uniform_int_distribution<std::size_t>(lo, hi)(rng_); }
  std::mt19937& rng() { return rng_; }

 private:
  double real() { return std::uniform_real_distribution<double>(-1000.0, 1000.0)(rng_); }
  std::mt19937 rng_;
  std::size_t max_seq_;
};

}  // namespace tactile::typesys::test
