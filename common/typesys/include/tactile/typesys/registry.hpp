#pragma once
// A registry of struct types parsed from IDL text. TypeRegistry::builtin() holds every type of the
// project's IDL contract (embedded at build time, tactile::idl_text).
//
// Supported IDL subset (anything else is rejected with an InvalidInput naming file:line):
//   modules; structs (final: no annotation, @final or @extensibility(FINAL)); members of the primitive
//   types (boolean octet char int8..uint64 short long "long long" "unsigned ..." float double), string,
//   string<N>, nested structs by (scoped) name, sequence<T>, sequence<T, N>, one-dimensional arrays
//   T name[N]; typedefs of those; #include "file.idl" (resolved among the given files, relative to the
//   IDL root or to the including file); include guards (#ifndef/#define/#endif, #pragma once) are
//   ignored. Informational annotations (@verbatim, @default, @unit, @range, @min, @max) are ignored.
//   Rejected: @key, @optional, @appendable, @mutable and other extensibility, unions, enums, bitsets,
//   maps, wstring/wchar, long double, fixed, inheritance, nested sequences, arrays of sequences,
//   multi-dimensional arrays, constants.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/typesys/types.hpp"

namespace tactile::typesys {

/// One IDL file: its path relative to the IDL root ("std_msgs/msg/Header.idl") and its text.
struct IdlSource {
  std::string path;
  std::string text;
};

/// Immutable once built: one registry (and its StructTypes) may be used from many threads at once.
class TypeRegistry {
 public:
  TypeRegistry();
  ~TypeRegistry();
  TypeRegistry(TypeRegistry&&) noexcept;
  TypeRegistry& operator=(TypeRegistry&&) noexcept;
  TypeRegistry(const TypeRegistry&) = delete;
  TypeRegistry& operator=(const TypeRegistry&) = delete;

  /// Every type of the project's IDL files (tactile::idl::embedded_files()), parsed once.
  static const TypeRegistry& builtin();

  /// Parses the files (each once, includes first). Throws InvalidInput naming file:line on an error.
  static TypeRegistry from_idl(const std::vector<IdlSource>& files);

  /// The type of that name in any form (ROS, short ROS, IDL scoped, DDS), or nullptr.
  const StructType* find(std::string_view name) const noexcept;
  /// Like find(); throws InvalidInput naming the unknown type when there is none.
  const StructType& at(std::string_view name) const;

  /// All types, sorted by IDL scoped name.
  std::vector<const StructType*> types() const;

  /// The files the registry was built from, in the order given.
  const std::vector<IdlSource>& sources() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactile::typesys
