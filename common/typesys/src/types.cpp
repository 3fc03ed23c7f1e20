#include "tactile/typesys/types.hpp"

#include <algorithm>
#include <functional>

namespace tactile::typesys {

std::size_t primitive_size(Primitive p) {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kOctet:
    case Primitive::kChar:
    case Primitive::kInt8:
    case Primitive::kUInt8:
      return 1;
    case Primitive::kInt16:
    case Primitive::kUInt16:
      return 2;
    case Primitive::kInt32:
    case Primitive::kUInt32:
    case Primitive::kFloat32:
      return 4;
    case Primitive::kInt64:
    case Primitive::kUInt64:
    case Primitive::kFloat64:
      return 8;
  }
  return 1;
}

std::string_view idl_spelling(Primitive p) {
  switch (p) {
    case Primitive::kBool:
      return "boolean";
    case Primitive::kOctet:
      return "octet";
    case Primitive::kChar:
      return "char";
    case Primitive::kInt8:
      return "int8";
    case Primitive::kUInt8:
      return "uint8";
    case Primitive::kInt16:
      return "int16";
    case Primitive::kUInt16:
      return "uint16";
    case Primitive::kInt32:
      return "int32";
    case Primitive::kUInt32:
      return "uint32";
    case Primitive::kInt64:
      return "int64";
    case Primitive::kUInt64:
      return "uint64";
    case Primitive::kFloat32:
      return "float";
    case Primitive::kFloat64:
      return "double";
  }
  return "?";
}

std::string_view msg_spelling(Primitive p) {
  switch (p) {
    case Primitive::kBool:
      return "bool";
    case Primitive::kOctet:
      return "byte";
    case Primitive::kChar:
      return "char";
    case Primitive::kInt8:
      return "int8";
    case Primitive::kUInt8:
      return "uint8";
    case Primitive::kInt16:
      return "int16";
    case Primitive::kUInt16:
      return "uint16";
    case Primitive::kInt32:
      return "int32";
    case Primitive::kUInt32:
      return "uint32";
    case Primitive::kInt64:
      return "int64";
    case Primitive::kUInt64:
      return "uint64";
    case Primitive::kFloat32:
      return "float32";
    case Primitive::kFloat64:
      return "float64";
  }
  return "?";
}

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
