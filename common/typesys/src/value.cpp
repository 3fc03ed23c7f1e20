#include "tactile/typesys/value.hpp"

#include <cmath>
#include <limits>

#include "tactile/core/error.hpp"

namespace tactile::typesys {

std::string_view Value::kind_name(Kind k) {
  switch (k) {
    case Kind::kBool:
      return "bool";
    case Kind::kInt:
      return "int";
    case Kind::kUInt:
      return "uint";
    case Kind::kFloat:
      return "float";
    case Kind::kString:
      return "string";
    case Kind::kBytes:
      return "bytes";
    case Kind::kList:
      return "list";
    case Kind::kStruct:
      return "struct";
  }
  return "?";
}

namespace {
[[noreturn]] void wrong_kind(Value::Kind have, std::string_view want) {
  throw InvalidInput("value is a " + std::string(Value::kind_name(have)) + ", not a " + std::string(want));
}
bool bytes_element(const ElementType& e) {
  return e.kind == ElementType::Kind::kPrimitive &&
         (e.primitive == Primitive::kUInt8 || e.primitive == Primitive::kOctet || e.primitive == Primitive::kChar);
}
}  // namespace

Value Value::defaults(const ElementType& element) {
  switch (element.kind) {
    case ElementType::Kind::kString:
      return Value(std::string());
    case ElementType::Kind::kStruct:
      return defaults(*element.struct_type);
    case ElementType::Kind::kPrimitive:
      if (element.primitive == Primitive::kBool) return Value(false);
      if (is_signed_integer(element.primitive)) return Value(std::int64_t{0});
      if (is_unsigned_integer(element.primitive)) return Value(std::uint64_t{0});
      return Value(0.0);
  }
  return Value();
}

Value Value::defaults(const Member& member) {
  const bool bytes = bytes_element(member.element);
  switch (member.collection) {
    case Collection::kSingle:
      return defaults(member.element);
    case Collection::kSequence:
      return bytes ? Value(Bytes{}) : Value(List{});
    case Collection::kArray:
      if (bytes) return Value(Bytes(member.length, 0));
      return Value(List(member.length, defaults(member.element)));
  }
  return Value();
}

Value Value::defaults(const StructType& type) {
  Struct s;
  s.type = &type;
  s.fields.reserve(type.members().size());
  for (const auto& m : type.members()) s.fields.push_back(defaults(m));
  return Value(std::move(s));
}

bool Value::as_bool() const {
  if (auto* b = std::get_if<bool>(&data_)) return *b;
  wrong_kind(kind(), "bool");
}

std::int64_t Value::as_int() const {
  switch (kind()) {
    case Kind::kInt:
      return std::get<std::int64_t>(data_);
    case Kind::kUInt: {
      const auto u = std::get<std::uint64_t>(data_);
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        throw InvalidInput("value " + std::to_string(u) + " does not fit a signed 64-bit integer");
      return static_cast<std::int64_t>(u);
    }
    case Kind::kFloat: {
      const double d = std::get<double>(data_);
      if (!(d == std::floor(d)) || d < -9.2233720368547758e18 || d >= 9.2233720368547758e18)
        throw InvalidInput("value " + std::to_string(d) + " is not an integer");
      return static_cast<std::int64_t>(d);
    }
    case Kind::kBool:
      return std::get<bool>(data_) ? 1 : 0;
    default:
      wrong_kind(kind(), "integer");
  }
}

std::uint64_t Value::as_uint() const {
  switch (kind()) {
    case Kind::kUInt:
      return std::get<std::uint64_t>(data_);
    case Kind::kInt: {
      const auto i = std::get<std::int64_t>(data_);
      if (i < 0) throw InvalidInput("value " + std::to_string(i) + " is negative, not an unsigned integer");
      return static_cast<std::uint64_t>(i);
    }
    case Kind::kFloat: {
      const double d = std::get<double>(data_);
      if (!(d == std::floor(d)) || d < 0 || d >= 1.8446744073709552e19)
        throw InvalidInput("value " + std::to_string(d) + " is not an unsigned integer");
      return static_cast<std::uint64_t>(d);
    }
    case Kind::kBool:
      return std::get<bool>(data_) ? 1 : 0;
    default:
      wrong_kind(kind(), "unsigned integer");
  }
}

double Value::as_float() const {
  switch (kind()) {
    case Kind::kFloat:
      return std::get<double>(data_);
    case Kind::kInt:
      return static_cast<double>(std::get<std::int64_t>(data_));
    case Kind::kUInt:
      return static_cast<double>(std::get<std::uint64_t>(data_));
    default:
      wrong_kind(kind(), "number");
  }
}

const std::string& Value::as_string() const {
  if (auto* s = std::get_if<std::string>(&data_)) return *s;
  wrong_kind(kind(), "string");
}
const Value::Bytes& Value::as_bytes() const {
  if (auto* b = std::get_if<Bytes>(&data_)) return *b;
  wrong_kind(kind(), "bytes");
}
Value::Bytes& Value::as_bytes() {
  if (auto* b = std::get_if<Bytes>(&data_)) return *b;
  wrong_kind(kind(), "bytes");
}
const Value::List& Value::as_list() const {
  if (auto* l = std::get_if<List>(&data_)) return *l;
  wrong_kind(kind(), "list");
}
Value::List& Value::as_list() {
  if (auto* l = std::get_if<List>(&data_)) return *l;
  wrong_kind(kind(), "list");
}
const Value::Struct& Value::as_struct() const {
  if (auto* s = std::get_if<Struct>(&data_)) return *s;
  wrong_kind(kind(), "struct");
}
Value::Struct& Value::as_struct() {
  if (auto* s = std::get_if<Struct>(&data_)) return *s;
  wrong_kind(kind(), "struct");
}

std::size_t Value::size() const {
  switch (kind()) {
    case Kind::kString:
      return std::get<std::string>(data_).size();
    case Kind::kBytes:
      return std::get<Bytes>(data_).size();
    case Kind::kList:
      return std::get<List>(data_).size();
    case Kind::kStruct:
      return std::get<Struct>(data_).fields.size();
    default:
      return 1;
  }
}

const Value& Value::operator[](std::string_view member) const {
  const Struct& s = as_struct();
  const std::size_t i = s.type ? s.type->index_of(member) : s.fields.size();
  if (i >= s.fields.size())
    throw InvalidInput("type " + (s.type ? s.type->ros_name() : std::string("?")) + " has no member '" +
                       std::string(member) + "'");
  return s.fields[i];
}
Value& Value::operator[](std::string_view member) {
  return const_cast<Value&>(static_cast<const Value&>(*this)[member]);
}
const Value& Value::operator[](std::size_t index) const {
  const List& l = as_list();
  if (index >= l.size())
    throw InvalidInput("index " + std::to_string(index) + " out of range (size " + std::to_string(l.size()) + ")");
  return l[index];
}
Value& Value::operator[](std::size_t index) { return const_cast<Value&>(static_cast<const Value&>(*this)[index]); }

const Value& Value::at_path(std::string_view path) const {
  const Value* v = this;
  std::size_t pos = 0;
  try {
    while (pos < path.size()) {
      if (path[pos] == '.' && ++pos >= path.size()) throw InvalidInput("ends with '.'");
      if (path[pos] == '[') {
        const auto close = path.find(']', pos);
        if (close == std::string_view::npos) throw InvalidInput("missing ']'");
        const std::string idx(path.substr(pos + 1, close - pos - 1));
        std::size_t used = 0;
        const unsigned long i = std::stoul(idx, &used);
        if (used != idx.size()) throw InvalidInput("bad index '" + idx + "'");
        v = &(*v)[static_cast<std::size_t>(i)];
        pos = close + 1;
        continue;
      }
      const auto end = path.find_first_of(".[", pos);
      const std::string_view name = path.substr(pos, end == std::string_view::npos ? path.size() - pos : end - pos);
      v = &(*v)[name];
      pos = end == std::string_view::npos ? path.size() : end;
    }
  } catch (const std::logic_error&) {
    throw InvalidInput("bad path '" + std::string(path) + "'");
  } catch (const InvalidInput& e) {
    throw InvalidInput("path '" + std::string(path) + "': " + e.what());
  }
  return *v;
}

bool operator==(const Value& a, const Value& b) {
  using K = Value::Kind;
  const K ka = a.kind(), kb = b.kind();
  const auto numeric = [](K k) { return k == K::kInt || k == K::kUInt || k == K::kFloat; };
  if (numeric(ka) && numeric(kb)) {
    if (ka == K::kFloat || kb == K::kFloat) {
      const double x = a.as_float(), y = b.as_float();
      return x == y || (std::isnan(x) && std::isnan(y));
    }
    if (ka == kb) return ka == K::kInt ? a.as_int() == b.as_int() : a.as_uint() == b.as_uint();
    const Value& s = ka == K::kInt ? a : b;
    const Value& u = ka == K::kInt ? b : a;
    return s.as_int() >= 0 && static_cast<std::uint64_t>(s.as_int()) == u.as_uint();
  }
  // A list of small unsigned numbers equals the same bytes (e.g. after a JSON round trip).
  if ((ka == K::kBytes && kb == K::kList) || (ka == K::kList && kb == K::kBytes)) {
    const Value::Bytes& bytes = ka == K::kBytes ? a.as_bytes() : b.as_bytes();
    const Value::List& list = ka == K::kList ? a.as_list() : b.as_list();
    if (bytes.size() != list.size()) return false;
    for (std::size_t i = 0; i < bytes.size(); ++i)
      if (!(list[i] == Value(std::uint64_t{bytes[i]}))) return false;
    return true;
  }
  if (ka != kb) return false;
  switch (ka) {
    case K::kBool:
      return a.as_bool() == b.as_bool();
    case K::kString:
      return a.as_string() == b.as_string();
    case K::kBytes:
      return a.as_bytes() == b.as_bytes();
    case K::kList:
      return a.as_list() == b.as_list();
    case K::kStruct:
      return a.as_struct().type == b.as_struct().type && a.as_struct().fields == b.as_struct().fields;
    default:
      return false;
  }
}

}  // namespace tactile::typesys
