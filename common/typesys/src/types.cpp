#include "tactile/typesys/types.hpp"

#include <algorithm>
#include <array>
#include <functional>

namespace tactile::typesys {

namespace {

struct PrimitiveInfo {
  std::size_t size;
  std::string_view idl;  ///< OMG IDL 4 spelling
  std::string_view msg;  ///< ROS 2 .msg spelling
};

// Indexed by Primitive (declaration order).
constexpr std::array<PrimitiveInfo, 13> kPrimitives = {{
    {1, "boolean", "bool"},  {1, "octet", "byte"},     {1, "char", "char"},     {1, "int8", "int8"},
    {1, "uint8", "uint8"},   {2, "int16", "int16"},    {2, "uint16", "uint16"}, {4, "int32", "int32"},
    {4, "uint32", "uint32"}, {8, "int64", "int64"},    {8, "uint64", "uint64"}, {4, "float", "float32"},
    {8, "double", "float64"},
}};
static_assert(static_cast<std::size_t>(Primitive::kFloat64) + 1 == kPrimitives.size());

const PrimitiveInfo* info(Primitive p) {
  const auto i = static_cast<std::size_t>(p);
  return i < kPrimitives.size() ? &kPrimitives[i] : nullptr;
}

}  // namespace

std::size_t primitive_size(Primitive p) { return info(p) ? info(p)->size : 1; }
std::string_view idl_spelling(Primitive p) { return info(p) ? info(p)->idl : "?"; }
std::string_view msg_spelling(Primitive p) { return info(p) ? info(p)->msg : "?"; }

bool is_signed_integer(Primitive p) {
  return p == Primitive::kInt8 || p == Primitive::kInt16 || p == Primitive::kInt32 || p == Primitive::kInt64;
}
bool is_unsigned_integer(Primitive p) {
  return p == Primitive::kOctet || p == Primitive::kChar || p == Primitive::kUInt8 || p == Primitive::kUInt16 ||
         p == Primitive::kUInt32 || p == Primitive::kUInt64;
}
bool is_floating(Primitive p) { return p == Primitive::kFloat32 || p == Primitive::kFloat64; }

std::string ElementType::idl_name() const {
  switch (kind) {
    case Kind::kPrimitive:
      return std::string(idl_spelling(primitive));
    case Kind::kString:
      return string_bound ? "string<" + std::to_string(string_bound) + ">" : std::string("string");
    case Kind::kStruct:
      return struct_type ? struct_type->idl_name() : std::string("?");
  }
  return "?";
}

std::string ElementType::msg_name() const {
  switch (kind) {
    case Kind::kPrimitive:
      return std::string(msg_spelling(primitive));
    case Kind::kString:
      return string_bound ? "string<=" + std::to_string(string_bound) : std::string("string");
    case Kind::kStruct:
      return struct_type ? struct_type->msg_name() : std::string("?");
  }
  return "?";
}

std::string Member::idl_type() const {
  switch (collection) {
    case Collection::kSingle:
      return element.idl_name();
    case Collection::kArray:
      return element.idl_name() + "[" + std::to_string(length) + "]";
    case Collection::kSequence:
      return "sequence<" + element.idl_name() + (length ? ", " + std::to_string(length) : std::string()) + ">";
  }
  return "?";
}

std::string Member::msg_type() const {
  switch (collection) {
    case Collection::kSingle:
      return element.msg_name();
    case Collection::kArray:
      return element.msg_name() + "[" + std::to_string(length) + "]";
    case Collection::kSequence:
      return element.msg_name() + (length ? "[<=" + std::to_string(length) + "]" : std::string("[]"));
  }
  return "?";
}

namespace {
std::string join(const std::vector<std::string>& parts, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) out += sep;
    out += parts[i];
  }
  return out;
}
}  // namespace

StructType::StructType(std::vector<std::string> scope, std::string name, std::string origin)
    : scope_(std::move(scope)), name_(std::move(name)), origin_(std::move(origin)) {
  const std::string prefix = join(scope_, "::");
  idl_name_ = prefix.empty() ? name_ : prefix + "::" + name_;
  const std::string ros_prefix = join(scope_, "/");
  ros_name_ = ros_prefix.empty() ? name_ : ros_prefix + "/" + name_;
  dds_name_ = prefix.empty() ? "dds_::" + name_ + "_" : prefix + "::dds_::" + name_ + "_";
}

std::string StructType::msg_name() const {
  if (scope_.size() == 2 && scope_[1] == "msg") return scope_[0] + "/" + name_;
  return ros_name_;
}

const Member* StructType::find(std::string_view member) const {
  for (const auto& m : members_)
    if (m.name == member) return &m;
  return nullptr;
}

std::size_t StructType::index_of(std::string_view member) const {
  for (std::size_t i = 0; i < members_.size(); ++i)
    if (members_[i].name == member) return i;
  return members_.size();
}

std::vector<const StructType*> StructType::direct_dependencies() const {
  std::vector<const StructType*> out;
  for (const auto& m : members_) {
    if (m.element.kind == ElementType::Kind::kStruct &&
        std::find(out.begin(), out.end(), m.element.struct_type) == out.end())
      out.push_back(m.element.struct_type);
  }
  return out;
}

std::vector<const StructType*> StructType::all_dependencies() const {
  std::vector<const StructType*> out;
  std::function<void(const StructType*)> visit = [&](const StructType* t) {
    for (const StructType* d : t->direct_dependencies()) {
      if (std::find(out.begin(), out.end(), d) != out.end()) continue;
      visit(d);
      out.push_back(d);
    }
  };
  visit(this);
  return out;
}

}  // namespace tactile::typesys
