#include "tactile/typesys/print.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "tactile/core/error.hpp"

namespace tactile::typesys {
namespace {

bool bytes_element(const ElementType& e) {
  return e.kind == ElementType::Kind::kPrimitive &&
         (e.primitive == Primitive::kUInt8 || e.primitive == Primitive::kOctet || e.primitive == Primitive::kChar);
}

// Replaces invalid UTF-8 sequences by U+FFFD so the text is safe for terminals and JSON.
std::string sanitize_utf8(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    bool ok = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
    if (ok && n == 2 && c < 0xc2) ok = false;  // overlong
    if (ok) {
      out.append(s.substr(i, n));
      i += n;
    } else {
      out += "\xef\xbf\xbd";
      ++i;
    }
  }
  return out;
}

std::string format_float(double d, bool single) {
  if (std::isnan(d)) return ".nan";
  if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto res =
      single ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(d)) : std::to_chars(buf, buf + sizeof buf, d);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

bool needs_quotes(std::string_view s) {
  if (s.empty()) return true;
  static const std::string_view words[] = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "~"};
  std::string lower;
  for (char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (auto w : words)
    if (lower == w) return true;
  const char first = s.front();
  if (std::string_view("-?:,[]{}#&*!|>'\"%@`+.0123456789 \t").find(first) != std::string_view::npos) return true;
  if (s.back() == ' ' || s.back() == '\t' || s.back() == ':') return true;
  if (s.find(": ") != std::string_view::npos || s.find(" #") != std::string_view::npos) return true;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) return true;
  }
  return false;
}

std::string quote(std::string_view raw) {
  const std::string s = sanitize_utf8(raw);
  if (!needs_quotes(s)) return s;
  bool printable = true;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) printable = false;
  }
  if (printable) {
    std::string out = "'";
    for (char c : s) {
      out += c;
      if (c == '\'') out += '\'';
    }
    return out + "'";
  }
  std::string out = "\"";
  static const char* hex = "0123456789abcdef";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += "\\x";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

class YamlWriter {
 public:
  explicit YamlWriter(const TextOptions& o) : o_(o) {}

  void write_struct(const StructType& type, const Value& v, std::size_t indent, bool first_dash) {
    const auto& fields = v.as_struct().fields;
    for (std::size_t i = 0; i < type.members().size() && i < fields.size(); ++i) {
      const Member& m = type.members()[i];
      if (!(first_dash && i == 0)) out_.append(indent, ' ');
      out_ += m.name;
      out_ += ':';
      write_member(m, fields[i], indent);
    }
  }

  std::string take() { return std::move(out_); }

 private:
  std::string scalar(const ElementType& e, const Value& v) {
    if (e.kind == ElementType::Kind::kString) {
      const std::string& s = v.as_string();
      if (o_.no_strings) return "'<string length: " + std::to_string(s.size()) + ">'";
      if (o_.truncate_length && s.size() > o_.truncate_length) return quote(s.substr(0, o_.truncate_length) + "...");
      return quote(s);
    }
    switch (v.kind()) {
      case Value::Kind::kBool:
        return v.as_bool() ? "true" : "false";
      case Value::Kind::kInt:
        return std::to_string(v.as_int());
      case Value::Kind::kUInt:
        return std::to_string(v.as_uint());
      case Value::Kind::kFloat:
        return format_float(v.as_float(), e.primitive == Primitive::kFloat32);
      case Value::Kind::kString:
        return quote(v.as_string());
      default:
        return "'<" + std::string(Value::kind_name(v.kind())) + ">'";
    }
  }

  // Writes after "name:" (no newline yet).
  void write_member(const Member& m, const Value& v, std::size_t indent) {
    if (m.collection == Collection::kSingle) {
      if (m.element.kind == ElementType::Kind::kStruct) {
        out_ += '\n';
        write_struct(*m.element.struct_type, v, indent + 2, false);
      } else {
        out_ += ' ';
        out_ += scalar(m.element, v);
        out_ += '\n';
      }
      return;
    }
    const std::size_t n = v.size();
    if (o_.no_arrays) {
      out_ += " '<" + std::string(m.collection == Collection::kArray ? "array" : "sequence") +
              " type: " + m.msg_type() + ", length: " + std::to_string(n) + ">'\n";
      return;
    }
    if (n == 0) {
      out_ += " []\n";
      return;
    }
    const std::size_t shown = o_.truncate_length ? std::min(n, o_.truncate_length) : n;
    const bool bytes = v.kind() == Value::Kind::kBytes;
    auto element = [&](std::size_t i) -> Value {
      return bytes ? Value(std::uint64_t{v.as_bytes()[i]}) : v.as_list()[i];
    };
    if (o_.flow_numeric_lists && m.element.kind == ElementType::Kind::kPrimitive) {
      out_ += " [";
      for (std::size_t i = 0; i < shown; ++i) {
        if (i) out_ += ", ";
        out_ += scalar(m.element, element(i));
      }
      if (shown < n) out_ += ", '...'";
      out_ += "]\n";
      return;
    }
    out_ += '\n';
    for (std::size_t i = 0; i < shown; ++i) {
      out_.append(indent, ' ');
      out_ += "- ";
      if (m.element.kind == ElementType::Kind::kStruct) {
        write_struct(*m.element.struct_type, element(i), indent + 2, true);
      } else {
        out_ += scalar(m.element, element(i));
        out_ += '\n';
      }
    }
    if (shown < n) {
      out_.append(indent, ' ');
      out_ += "- '...'\n";
    }
  }

  const TextOptions& o_;
  std::string out_;
};

// float32 values are held as the exact double of the float; printed that way they read
// 0.10000000149011612. The shortest decimal that reads back to the same float32 ("0.1") is what people
// expect and still gives the same float to any reader that stores it as float32.
double shortest_float32(double d) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, static_cast<float>(d));
  double out = d;
  std::from_chars(buf, res.ptr, out);
  return out;
}

class JsonWriter {
 public:
  explicit JsonWriter(const JsonOptions& o) : o_(o) {}

  nlohmann::ordered_json value(const Value& v, const ElementType* element) const {
    switch (v.kind()) {
      case Value::Kind::kBool:
        return v.as_bool();
      case Value::Kind::kInt:
        return v.as_int();
      case Value::Kind::kUInt:
        return v.as_uint();
      case Value::Kind::kFloat: {
        const double d = v.as_float();
        if (!std::isfinite(d)) return nullptr;
        const bool single =
            element && element->kind == ElementType::Kind::kPrimitive && element->primitive == Primitive::kFloat32;
        return single && o_.shortest_float32 ? shortest_float32(d) : d;
      }
      case Value::Kind::kString:
        return sanitize_utf8(v.as_string());
      case Value::Kind::kBytes: {
        auto a = nlohmann::ordered_json::array();
        for (std::uint8_t b : v.as_bytes()) a.push_back(b);
        return a;
      }
      case Value::Kind::kList: {
        auto a = nlohmann::ordered_json::array();
        for (const Value& e : v.as_list()) a.push_back(value(e, element));
        return a;
      }
      case Value::Kind::kStruct: {
        auto o = nlohmann::ordered_json::object();
        const Value::Struct& s = v.as_struct();
        for (std::size_t i = 0; i < s.fields.size(); ++i) {
          const Member* m = s.type && i < s.type->members().size() ? &s.type->members()[i] : nullptr;
          o[m ? m->name : "field" + std::to_string(i)] = value(s.fields[i], m ? &m->element : nullptr);
        }
        return o;
      }
    }
    return nullptr;
  }

 private:
  const JsonOptions& o_;
};

class JsonReader {
 public:
  explicit JsonReader(const StructType& root) : root_(root) {}

  Value read_struct(const StructType& type, const nlohmann::ordered_json& j) {
    if (!j.is_object()) fail("expected an object for " + type.ros_name() + ", got " + j.type_name());
    Value v = Value::defaults(type);
    auto& fields = v.as_struct().fields;
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::size_t i = type.index_of(it.key());
      if (i >= type.members().size()) fail("unknown member '" + it.key() + "' of " + type.ros_name());
      const Member& m = type.members()[i];
      push(m.name);
      fields[i] = read_member(m, it.value());
      pop();
    }
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(root_.ros_name() + ": JSON " + (path_.empty() ? std::string("(top level)") : path_) + ": " +
                       what);
  }
  void push(const std::string& s) {
    stack_.push_back(path_.size());
    if (!path_.empty()) path_ += '.';
    path_ += s;
  }
  void push_index(std::size_t i) {
    stack_.push_back(path_.size());
    path_ += '[';
    path_ += std::to_string(i);
    path_ += ']';
  }
  void pop() {
    path_.resize(stack_.back());
    stack_.pop_back();
  }

  Value read_primitive(Primitive p, const nlohmann::ordered_json& j) {
    if (p == Primitive::kBool) {
      if (!j.is_boolean()) fail(std::string("expected a boolean, got ") + j.type_name());
      return Value(j.get<bool>());
    }
    if (is_floating(p)) {
      if (j.is_null()) return Value(std::numeric_limits<double>::quiet_NaN());
      if (!j.is_number()) fail(std::string("expected a number, got ") + j.type_name());
      const double d = j.get<double>();
      if (p == Primitive::kFloat64) return Value(d);
      // Held as the exact value the float32 will have on the wire, as decode_cdr gives it.
      if (std::isfinite(d) && std::fabs(d) > static_cast<double>(std::numeric_limits<float>::max()))
        fail("value " + j.dump() + " is out of range for float");
      return Value(static_cast<double>(static_cast<float>(d)));
    }
    if (!j.is_number_integer()) fail(std::string("expected an integer, got ") + j.dump());
    const std::size_t bits = primitive_size(p) * 8;
    if (is_signed_integer(p)) {
      if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
        fail("value " + j.dump() + " is out of range for " + std::string(idl_spelling(p)));
      const std::int64_t i = j.get<std::int64_t>();
      const std::int64_t hi = bits == 64 ? INT64_MAX : (std::int64_t{1} << (bits - 1)) - 1;
      if (i > hi || i < -hi - 1) fail("value " + j.dump() + " is out of range for " + std::string(idl_spelling(p)));
      return Value(i);
    }
    if (!j.is_number_unsigned()) fail("value " + j.dump() + " is out of range for " + std::string(idl_spelling(p)));
    const std::uint64_t u = j.get<std::uint64_t>();
    if (bits < 64 && u >= (std::uint64_t{1} << bits))
      fail("value " + j.dump() + " is out of range for " + std::string(idl_spelling(p)));
    return Value(u);
  }

  Value read_element(const ElementType& e, const nlohmann::ordered_json& j) {
    switch (e.kind) {
      case ElementType::Kind::kPrimitive:
        return read_primitive(e.primitive, j);
      case ElementType::Kind::kStruct:
        return read_struct(*e.struct_type, j);
      case ElementType::Kind::kString:
        if (!j.is_string()) fail(std::string("expected a string, got ") + j.type_name());
        return Value(j.get<std::string>());
    }
    return Value();
  }

  Value read_member(const Member& m, const nlohmann::ordered_json& j) {
    if (m.collection == Collection::kSingle) return read_element(m.element, j);
    if (!j.is_array()) fail("expected an array for " + m.idl_type() + ", got " + j.type_name());
    if (m.collection == Collection::kArray && j.size() != m.length)
      fail("array " + m.idl_type() + " needs " + std::to_string(m.length) + " elements, got " +
           std::to_string(j.size()));
    if (m.collection == Collection::kSequence && m.length && j.size() > m.length)
      fail("sequence of " + std::to_string(j.size()) + " elements exceeds its bound " + std::to_string(m.length));
    if (bytes_element(m.element)) {
      Value::Bytes b;
      b.reserve(j.size());
      for (std::size_t i = 0; i < j.size(); ++i) {
        push_index(i);
        b.push_back(static_cast<std::uint8_t>(read_primitive(m.element.primitive, j[i]).as_uint()));
        pop();
      }
      return Value(std::move(b));
    }
    Value::List list;
    list.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) {
      push_index(i);
      list.push_back(read_element(m.element, j[i]));
      pop();
    }
    return Value(std::move(list));
  }

  const StructType& root_;
  std::string path_;
  std::vector<std::size_t> stack_;
};

}  // namespace

std::string to_yaml(const Value& message, const TextOptions& options) {
  if (!message.is_struct() || !message.as_struct().type)
    throw InvalidInput("to_yaml needs a struct value, not a " + std::string(Value::kind_name(message.kind())));
  YamlWriter w(options);
  w.write_struct(*message.as_struct().type, message, 0, false);
  return w.take();
}

nlohmann::ordered_json to_json(const Value& message, const JsonOptions& options) {
  return JsonWriter(options).value(message, nullptr);
}

Value from_json(const StructType& type, const nlohmann::ordered_json& json) {
  return JsonReader(type).read_struct(type, json);
}

}  // namespace tactile::typesys
