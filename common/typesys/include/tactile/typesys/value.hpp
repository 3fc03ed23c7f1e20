#pragma once
// A dynamic value of a message: a tree of scalars, strings, lists and structs, shaped by a StructType.
// Integers are held as int64/uint64 and floats as double whatever their IDL width; the type the value
// is encoded with decides the wire width (and encode_cdr checks the range). Sequences and arrays of
// 8-bit unsigned elements (uint8, octet, char) are held compactly as bytes.
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tactile/typesys/types.hpp"

namespace tactile::typesys {

class Value {
 public:
  enum class Kind : std::uint8_t { kBool, kInt, kUInt, kFloat, kString, kBytes, kList, kStruct };
  using Bytes = std::vector<std::uint8_t>;
  using List = std::vector<Value>;
  /// A struct value: its type and one value per member, in member order.
  struct Struct {
    const StructType* type = nullptr;
    std::vector<Value> fields;
  };

  Value() : data_(false) {}
  Value(bool v) : data_(v) {}
  Value(int v) : data_(static_cast<std::int64_t>(v)) {}
  Value(long v) : data_(static_cast<std::int64_t>(v)) {}
  Value(long long v) : data_(static_cast<std::int64_t>(v)) {}
  Value(unsigned v) : data_(static_cast<std::uint64_t>(v)) {}
  Value(unsigned long v) : data_(static_cast<std::uint64_t>(v)) {}
  Value(unsigned long long v) : data_(static_cast<std::uint64_t>(v)) {}
  Value(float v) : data_(static_cast<double>(v)) {}
  Value(double v) : data_(v) {}
  Value(const char* v) : data_(std::string(v)) {}
  Value(std::string v) : data_(std::move(v)) {}
  Value(std::string_view v) : data_(std::string(v)) {}
  Value(Bytes v) : data_(std::move(v)) {}
  Value(List v) : data_(std::move(v)) {}
  Value(Struct v) : data_(std::move(v)) {}

  /// The default value of a type: zeros, false, empty strings and sequences, arrays of N defaults.
  static Value defaults(const StructType& type);
  /// The default value of one member of a struct.
  static Value defaults(const Member& member);
  /// The default value of one element of a member.
  static Value defaults(const ElementType& element);

  Kind kind() const { return static_cast<Kind>(data_.index()); }
  bool is_struct() const { return kind() == Kind::kStruct; }

  // Typed access; each throws InvalidInput naming the kinds when the value is of another kind.
  // as_int/as_uint/as_float convert between the numeric kinds when the value fits exactly.
  bool as_bool() const;
  std::int64_t as_int() const;
  std::uint64_t as_uint() const;
  double as_float() const;
  const std::string& as_string() const;
  const Bytes& as_bytes() const;
  Bytes& as_bytes();
  const List& as_list() const;
  List& as_list();
  const Struct& as_struct() const;
  Struct& as_struct();

  /// Number of elements of a list or bytes value, or of fields of a struct, or characters of a string.
  std::size_t size() const;

  /// Member of a struct value by name; throws InvalidInput naming the member and the type if absent.
  const Value& operator[](std::string_view member) const;
  Value& operator[](std::string_view member);
  /// Element of a list value (a Value, not for bytes: use as_bytes()); throws InvalidInput out of range.
  const Value& operator[](std::size_t index) const;
  Value& operator[](std::size_t index);
  /// Follows a path "header.stamp.sec", "counters[2].name"; throws InvalidInput naming the path.
  const Value& at_path(std::string_view path) const;

  /// Deep equality. Numbers compare by value across kinds; NaN equals NaN (for round-trip checks).
  friend bool operator==(const Value& a, const Value& b);
  friend bool operator!=(const Value& a, const Value& b) { return !(a == b); }

  static std::string_view kind_name(Kind k);

 private:
  std::variant<bool, std::int64_t, std::uint64_t, double, std::string, Bytes, List, Struct> data_;
};

}  // namespace tactile::typesys
