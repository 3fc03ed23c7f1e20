#include "fixtures.hpp"

#include <cmath>
#include <limits>

namespace tactile::test {
namespace {

using typesys::Collection;
using typesys::ElementType;
using typesys::Primitive;
using typesys::StructType;
using typesys::Value;

uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t hash(const std::string& s, uint64_t seed) {
  uint64_t h = mix(seed);
  for (char c : s) h = mix(h ^ static_cast<unsigned char>(c));
  return h;
}

Value primitive(Primitive p, uint64_t r) {
  switch (p) {
    case Primitive::kBool:
      return Value(static_cast<bool>(r & 1));
    case Primitive::kOctet:
    case Primitive::kChar:
    case Primitive::kUInt8:
      return Value(static_cast<unsigned>(r & 0xff));
    case Primitive::kInt8:
      return Value(static_cast<int>(static_cast<int8_t>(r)));
    case Primitive::kInt16:
      return Value(static_cast<int>(static_cast<int16_t>(r)));
    case Primitive::kUInt16:
      return Value(static_cast<unsigned>(static_cast<uint16_t>(r)));
    case Primitive::kInt32:
      return Value(static_cast<long long>(static_cast<int32_t>(r)));
    case Primitive::kUInt32:
      // builtin_interfaces/Time.nanosec must stay below 1e9 to be a valid stamp.
      return Value(static_cast<unsigned long long>(static_cast<uint32_t>(r) % 1'000'000'000u));
    case Primitive::kInt64:
      return Value(static_cast<long long>(r));
    case Primitive::kUInt64:
      return Value(static_cast<unsigned long long>(r));
    case Primitive::kFloat32:
      return Value(static_cast<double>(static_cast<float>(static_cast<int32_t>(r % 200001) - 100000) / 1024.0f));
    case Primitive::kFloat64:
      return Value(static_cast<double>(static_cast<int64_t>(r % 2000001) - 1000000) / 3.0);
  }
  return Value();
}

Value element(const ElementType& e, const std::string& path, uint64_t seed);

Value fill_struct(const StructType& t, const std::string& path, uint64_t seed) {
  Value::Struct s{&t, {}};
  for (const auto& m : t.members()) {
    const std::string p = path.empty() ? m.name : path + "." + m.name;
    const uint64_t r = hash(p, seed);
    auto one = [&](size_t i) { return element(m.element, p + "[" + std::to_string(i) + "]", seed); };
    if (m.collection == Collection::kSingle) {
      s.fields.push_back(element(m.element, p, seed));
      continue;
    }
    size_t n = m.collection == Collection::kArray ? m.length : static_cast<size_t>(r % 6);  // sequences 0..5 long
    if (m.collection == Collection::kSequence && m.length > 0 && n > m.length) n = m.length;
    const bool bytes = m.element.kind == ElementType::Kind::kPrimitive &&
                       (m.element.primitive == Primitive::kUInt8 || m.element.primitive == Primitive::kOctet ||
                        m.element.primitive == Primitive::kChar);
    if (bytes) {
      Value::Bytes b;
      for (size_t i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(mix(r + i)));
      s.fields.emplace_back(std::move(b));
    } else {
      Value::List l;
      for (size_t i = 0; i < n; ++i) l.push_back(one(i));
      s.fields.emplace_back(std::move(l));
    }
  }
  return Value(std::move(s));
}

Value element(const ElementType& e, const std::string& path, uint64_t seed) {
  const uint64_t r = hash(path, seed);
  switch (e.kind) {
    case ElementType::Kind::kPrimitive:
      return primitive(e.primitive, r);
    case ElementType::Kind::kString: {
      std::string s;
      const size_t n = r % 8;  // 0..7 characters: every alignment after the length
      for (size_t i = 0; i < n; ++i) s.push_back(static_cast<char>('a' + (mix(r + i) % 26)));
      return Value(s);
    }
    case ElementType::Kind::kStruct:
      return fill_struct(*e.struct_type, path, seed);
  }
  return Value();
}

std::string show(const Value& v) {
  switch (v.kind()) {
    case Value::Kind::kBool:
      return v.as_bool() ? "true" : "false";
    case Value::Kind::kInt:
      return std::to_string(v.as_int());
    case Value::Kind::kUInt:
      return std::to_string(v.as_uint());
    case Value::Kind::kFloat:
      return std::to_string(v.as_float());
    case Value::Kind::kString:
      return "'" + v.as_string() + "'";
    case Value::Kind::kBytes:
      return "<" + std::to_string(v.as_bytes().size()) + " bytes>";
    case Value::Kind::kList:
      return "<list of " + std::to_string(v.as_list().size()) + ">";
    case Value::Kind::kStruct:
      return "<struct>";
  }
  return "?";
}

}  // namespace

Value make_fixture(const StructType& type, uint64_t seed) { return fill_struct(type, "", seed); }

std::optional<std::string> first_difference(const Value& a, const Value& b, const std::string& path) {
  if (a == b) return std::nullopt;
  const std::string where = path.empty() ? "(message)" : path;
  if (a.kind() == Value::Kind::kStruct && b.kind() == Value::Kind::kStruct) {
    const auto& sa = a.as_struct();
    const auto& sb = b.as_struct();
    for (size_t i = 0; i < sa.fields.size() && i < sb.fields.size(); ++i) {
      const std::string p = (path.empty() ? "" : path + ".") + sa.type->members()[i].name;
      if (auto d = first_difference(sa.fields[i], sb.fields[i], p)) return d;
    }
  }
  if (a.kind() == Value::Kind::kList && b.kind() == Value::Kind::kList) {
    const auto& la = a.as_list();
    const auto& lb = b.as_list();
    if (la.size() != lb.size()) {
      return where + ": " + std::to_string(la.size()) + " elements != " + std::to_string(lb.size());
    }
    for (size_t i = 0; i < la.size(); ++i) {
      if (auto d = first_difference(la[i], lb[i], path + "[" + std::to_string(i) + "]")) return d;
    }
  }
  return where + ": " + show(a) + " != " + show(b);
}

void Tally::check(const StructType& type, const Value& expected, std::span<const uint8_t> bytes) {
  try {
    const auto got = typesys::decode_cdr(type, bytes);
    if (auto d = first_difference(expected, got)) {
      ++bad;
      if (first_error.empty()) first_error = *d;
    } else {
      ++good;
    }
  } catch (const std::exception& e) {
    ++bad;
    if (first_error.empty()) first_error = e.what();
  }
}

}  // namespace tactile::test
