#include "tactile/typesys/cdr.hpp"

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::typesys {
namespace {

bool bytes_element(const ElementType& e) {
  return e.kind == ElementType::Kind::kPrimitive &&
         (e.primitive == Primitive::kUInt8 || e.primitive == Primitive::kOctet || e.primitive == Primitive::kChar);
}

std::size_t min_element_size(const ElementType& e) {
  switch (e.kind) {
    case ElementType::Kind::kPrimitive:
      return primitive_size(e.primitive);
    case ElementType::Kind::kString:
      return 4;
    case ElementType::Kind::kStruct:
      return min_body_size(*e.struct_type);
  }
  return 1;
}

// The field path of the value being read or written, formatted only when an error is reported.
class Path {
 public:
  void push(const std::string* member) { items_.push_back({member, 0}); }
  void push(std::size_t index) { items_.push_back({nullptr, index}); }
  void pop() { items_.pop_back(); }
  std::string str() const {
    std::string out;
    for (const auto& it : items_) {
      if (it.member) {
        if (!out.empty()) out += '.';
        out += *it.member;
      } else {
        out += '[' + std::to_string(it.index) + ']';
      }
    }
    return out.empty() ? std::string("(top level)") : out;
  }

 private:
  struct Item {
    const std::string* member;
    std::size_t index;
  };
  std::vector<Item> items_;
};

struct HeaderInfo {
  Endian endian;
  CdrVersion version;
  std::size_t padding;
};

HeaderInfo read_header(const StructType& type, std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 4)
    throw InvalidInput(type.ros_name() + ": " + std::to_string(bytes.size()) +
                       " bytes are too short for a CDR encapsulation header");
  const unsigned id = (static_cast<unsigned>(bytes[0]) << 8) | bytes[1];
  HeaderInfo h{};
  switch (id) {
    case 0x0000:
      h = {Endian::kBig, CdrVersion::kXcdr1, 0};
      break;
    case 0x0001:
      h = {Endian::kLittle, CdrVersion::kXcdr1, 0};
      break;
    case 0x0006:
      h = {Endian::kBig, CdrVersion::kXcdr2, 0};
      break;
    case 0x0007:
      h = {Endian::kLittle, CdrVersion::kXcdr2, 0};
      break;
    default: {
      static const char* hex = "0123456789abcdef";
      std::string shown;
      for (int i = 0; i < 2; ++i) {
        shown += hex[bytes[i] >> 4];
        shown += hex[bytes[i] & 15];
        if (i == 0) shown += ' ';
      }
      std::string what = id == 0x0002 || id == 0x0003   ? " (PL_CDR: mutable types are not supported)"
                         : id >= 0x0008 && id <= 0x000b ? " (XCDR2 appendable/mutable types are not supported)"
                                                        : "";
      throw InvalidInput(type.ros_name() + ": unsupported CDR encapsulation " + shown + what +
                         "; expected 00 01 (CDR LE) or 00 00 (CDR BE)");
    }
  }
  h.padding = bytes[3] & 3u;
  return h;
}

class Reader {
 public:
  Reader(const StructType& root, std::span<const std::uint8_t> body, const HeaderInfo& h)
      : root_(root),
        data_(body.data()),
        size_(body.size()),
        swap_((h.endian == Endian::kLittle) != (std::endian::native == std::endian::little)),
        max_align_(h.version == CdrVersion::kXcdr1 ? 8 : 4),
        xcdr2_(h.version == CdrVersion::kXcdr2) {}

  template <bool kBuild>
  Value read_struct(const StructType& type) {
    Value::Struct s;
    s.type = &type;
    if constexpr (kBuild) s.fields.reserve(type.members().size());
    for (const Member& m : type.members()) {
      path_.push(&m.name);
      if constexpr (kBuild) {
        s.fields.push_back(read_member<true>(m));
      } else {
        read_member<false>(m);
      }
      path_.pop();
    }
    return Value(std::move(s));
  }

  void finish(std::size_t padding, bool allow_trailing) {
    const std::size_t left = size_ - pos_;
    if (left > std::max<std::size_t>(padding, 3) && !allow_trailing)
      throw InvalidInput(root_.ros_name() + ": " + std::to_string(left) +
                         " unexpected bytes after the end of the message at body offset " + std::to_string(pos_) +
                         " (body size " + std::to_string(size_) + ")");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(root_.ros_name() + ": field " + path_.str() + ": " + what + " at body offset " +
                       std::to_string(pos_) + " (body size " + std::to_string(size_) + ")");
  }

  void align(std::size_t n) {
    n = std::min(n, max_align_);
    const std::size_t pad = (n - pos_ % n) % n;
    if (pad > size_ - pos_) fail("truncated: " + std::to_string(pad) + " alignment bytes missing");
    pos_ += pad;
  }

  void need(std::size_t n, const char* what) {
    if (n > size_ - pos_)
      fail(std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(size_ - pos_) + " left");
  }

  template <typename T>
  T raw() {
    align(sizeof(T));
    need(sizeof(T), "a value");
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (swap_) v = byteswap(v);
    return v;
  }

  template <typename T>
  static T byteswap(T v) {
    if constexpr (sizeof(T) == 1) {
      return v;
    } else {
      unsigned char b[sizeof(T)];
      std::memcpy(b, &v, sizeof(T));
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
      std::memcpy(&v, b, sizeof(T));
      return v;
    }
  }

  template <bool kBuild>
  Value read_primitive(Primitive p) {
    switch (p) {
      case Primitive::kBool: {
        const auto b = raw<std::uint8_t>();
        if (b > 1) {
          --pos_;
          fail("bool byte is " + std::to_string(b) + ", not 0 or 1");
        }
        return Value(b == 1);
      }
      case Primitive::kOctet:
      case Primitive::kChar:
      case Primitive::kUInt8:
        return Value(std::uint64_t{raw<std::uint8_t>()});
      case Primitive::kInt8:
        return Value(std::int64_t{raw<std::int8_t>()});
      case Primitive::kInt16:
        return Value(std::int64_t{raw<std::int16_t>()});
      case Primitive::kUInt16:
        return Value(std::uint64_t{raw<std::uint16_t>()});
      case Primitive::kInt32:
        return Value(std::int64_t{raw<std::int32_t>()});
      case Primitive::kUInt32:
        return Value(std::uint64_t{raw<std::uint32_t>()});
      case Primitive::kInt64:
        return Value(std::int64_t{raw<std::int64_t>()});
      case Primitive::kUInt64:
        return Value(std::uint64_t{raw<std::uint64_t>()});
      case Primitive::kFloat32:
        return Value(static_cast<double>(std::bit_cast<float>(raw<std::uint32_t>())));
      case Primitive::kFloat64:
        return Value(std::bit_cast<double>(raw<std::uint64_t>()));
    }
    return Value();
  }

  template <bool kBuild>
  Value read_element(const ElementType& e) {
    switch (e.kind) {
      case ElementType::Kind::kPrimitive:
        return read_primitive<kBuild>(e.primitive);
      case ElementType::Kind::kStruct:
        return read_struct<kBuild>(*e.struct_type);
      case ElementType::Kind::kString: {
        const std::uint32_t len = raw<std::uint32_t>();
        if (len == 0) return Value(std::string());  // some writers send 0 for an empty string
        if (len > size_ - pos_)
          fail("string length " + std::to_string(len) + " exceeds the " + std::to_string(size_ - pos_) + " bytes left");
        if (data_[pos_ + len - 1] != 0) fail("string of length " + std::to_string(len) + " lacks its NUL");
        if (e.string_bound && len - 1 > e.string_bound)
          fail("string of " + std::to_string(len - 1) + " characters exceeds its bound " +
               std::to_string(e.string_bound));
        const char* start = reinterpret_cast<const char*>(data_ + pos_);
        pos_ += len;
        if constexpr (kBuild) return Value(std::string(start, len - 1));
        return Value();
      }
    }
    return Value();
  }

  template <typename T>
  T raw_at(std::size_t at) const {
    T v;
    std::memcpy(&v, data_ + at, sizeof(T));
    return swap_ ? byteswap(v) : v;
  }

  // Primitive elements are contiguous once the first is aligned (their size is a multiple of their
  // alignment), so they are checked once and converted in a tight loop.
  template <bool kBuild>
  Value read_primitives(Primitive p, std::size_t n) {
    const std::size_t sz = primitive_size(p);
    if (n == 0) return Value(Value::List{});
    align(sz);
    if (n > (size_ - pos_) / sz)
      fail(std::to_string(n) + " elements of " + std::to_string(sz) + " bytes exceed the " +
           std::to_string(size_ - pos_) + " bytes left");
    const std::size_t start = pos_;
    Value::List list;
    if (p == Primitive::kBool) {
      for (std::size_t i = 0; i < n; ++i) {
        if (data_[start + i] > 1) {
          pos_ = start + i;
          path_.push(i);
          fail("bool byte is " + std::to_string(data_[start + i]) + ", not 0 or 1");
        }
      }
    }
    if constexpr (kBuild) {
      list.reserve(n);
      for (std::size_t i = 0, at = start; i < n; ++i, at += sz) {
        switch (p) {
          case Primitive::kBool:
            list.emplace_back(data_[at] == 1);
            break;
          case Primitive::kOctet:
          case Primitive::kChar:
          case Primitive::kUInt8:
            list.emplace_back(std::uint64_t{data_[at]});
            break;
          case Primitive::kInt8:
            list.emplace_back(std::int64_t{raw_at<std::int8_t>(at)});
            break;
          case Primitive::kInt16:
            list.emplace_back(std::int64_t{raw_at<std::int16_t>(at)});
            break;
          case Primitive::kUInt16:
            list.emplace_back(std::uint64_t{raw_at<std::uint16_t>(at)});
            break;
          case Primitive::kInt32:
            list.emplace_back(std::int64_t{raw_at<std::int32_t>(at)});
            break;
          case Primitive::kUInt32:
            list.emplace_back(std::uint64_t{raw_at<std::uint32_t>(at)});
            break;
          case Primitive::kInt64:
            list.emplace_back(std::int64_t{raw_at<std::int64_t>(at)});
            break;
          case Primitive::kUInt64:
            list.emplace_back(std::uint64_t{raw_at<std::uint64_t>(at)});
            break;
          case Primitive::kFloat32:
            list.emplace_back(static_cast<double>(std::bit_cast<float>(raw_at<std::uint32_t>(at))));
            break;
          case Primitive::kFloat64:
            list.emplace_back(std::bit_cast<double>(raw_at<std::uint64_t>(at)));
            break;
        }
      }
    }
    pos_ = start + n * sz;
    return Value(std::move(list));
  }

  template <bool kBuild>
  Value read_elements(const Member& m, std::size_t n) {
    if (bytes_element(m.element)) {
      need(n, "the elements");
      Value::Bytes b;
      if constexpr (kBuild) b.assign(data_ + pos_, data_ + pos_ + n);
      pos_ += n;
      return Value(std::move(b));
    }
    if (m.element.kind == ElementType::Kind::kPrimitive) return read_primitives<kBuild>(m.element.primitive, n);
    const std::size_t min_size = std::max<std::size_t>(min_element_size(m.element), 1);
    if (n > (size_ - pos_) / min_size)
      fail(std::to_string(n) + " elements of at least " + std::to_string(min_size) + " bytes exceed the " +
           std::to_string(size_ - pos_) + " bytes left");
    Value::List list;
    if constexpr (kBuild) list.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      path_.push(i);
      if constexpr (kBuild) {
        list.push_back(read_element<true>(m.element));
      } else {
        read_element<false>(m.element);
      }
      path_.pop();
    }
    return Value(std::move(list));
  }

  template <bool kBuild>
  Value read_member(const Member& m) {
    if (m.collection == Collection::kSingle) return read_element<kBuild>(m.element);
    // XCDR2 puts a DHEADER (byte length of what follows) before collections of non-primitive elements.
    const bool dheader = xcdr2_ && m.element.kind != ElementType::Kind::kPrimitive;
    std::size_t end = 0;
    if (dheader) {
      const std::uint32_t len = raw<std::uint32_t>();
      if (len > size_ - pos_)
        fail("DHEADER length " + std::to_string(len) + " exceeds the " + std::to_string(size_ - pos_) + " bytes left");
      end = pos_ + len;
    }
    Value v;
    if (m.collection == Collection::kArray) {
      v = read_elements<kBuild>(m, m.length);
    } else {
      const std::uint32_t n = raw<std::uint32_t>();
      if (m.length && n > m.length)
        fail("sequence count " + std::to_string(n) + " exceeds its bound " + std::to_string(m.length));
      v = read_elements<kBuild>(m, n);
    }
    if (dheader && pos_ != end)
      fail("DHEADER announced " + std::to_string(end) + " as the end of the collection, its elements end at " +
           std::to_string(pos_));
    return v;
  }

  const StructType& root_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
  std::size_t max_align_;
  bool xcdr2_;
  Path path_;
};

class Writer {
 public:
  Writer(const StructType& root, const EncodeOptions& o)
      : root_(root),
        swap_((o.endian == Endian::kLittle) != (std::endian::native == std::endian::little)),
        max_align_(o.version == CdrVersion::kXcdr1 ? 8 : 4),
        xcdr2_(o.version == CdrVersion::kXcdr2) {
    const std::uint8_t id =
        o.version == CdrVersion::kXcdr1 ? (o.endian == Endian::kLittle ? 1 : 0) : (o.endian == Endian::kLittle ? 7 : 6);
    out_ = {0, id, 0, 0};
  }

  void write_struct(const StructType& type, const Value& v) {
    if (!v.is_struct())
      fail("expected a " + type.ros_name() + " struct, got a " + std::string(Value::kind_name(v.kind())));
    const Value::Struct& s = v.as_struct();
    if (s.type != &type && (!s.type || s.type->idl_name() != type.idl_name()))
      fail("expected a " + type.ros_name() + " value, got a " + (s.type ? s.type->ros_name() : std::string("?")));
    if (s.fields.size() != type.members().size())
      fail("a " + type.ros_name() + " has " + std::to_string(type.members().size()) + " members, the value " +
           std::to_string(s.fields.size()));
    for (std::size_t i = 0; i < s.fields.size(); ++i) {
      const Member& m = type.members()[i];
      path_.push(&m.name);
      write_member(m, s.fields[i]);
      path_.pop();
    }
  }

  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(root_.ros_name() + ": field " + path_.str() + ": " + what);
  }

  void align(std::size_t n) {
    n = std::min(n, max_align_);
    const std::size_t pad = (n - (out_.size() - 4) % n) % n;
    if (pad) out_.resize(out_.size() + pad, 0);
  }

  template <typename T>
  void raw(T v) {
    align(sizeof(T));
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (swap_)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    const std::size_t at = out_.size();
    out_.resize(at + sizeof(T));
    std::memcpy(out_.data() + at, b, sizeof(T));
  }

  template <typename T>
  T checked_int(const Value& v, Primitive p) {
    if constexpr (std::is_signed_v<T>) {
      const std::int64_t i = v.as_int();
      if (i < std::numeric_limits<T>::min() || i > std::numeric_limits<T>::max())
        fail("value " + std::to_string(i) + " is out of range for " + std::string(idl_spelling(p)));
      return static_cast<T>(i);
    } else {
      const std::uint64_t u = v.as_uint();
      if (u > std::numeric_limits<T>::max())
        fail("value " + std::to_string(u) + " is out of range for " + std::string(idl_spelling(p)));
      return static_cast<T>(u);
    }
  }

  void write_primitive(Primitive p, const Value& v) {
    try {
      switch (p) {
        case Primitive::kBool:
          raw<std::uint8_t>(v.as_bool() ? 1 : 0);
          return;
        case Primitive::kOctet:
        case Primitive::kChar:
        case Primitive::kUInt8:
          raw(checked_int<std::uint8_t>(v, p));
          return;
        case Primitive::kInt8:
          raw(checked_int<std::int8_t>(v, p));
          return;
        case Primitive::kInt16:
          raw(checked_int<std::int16_t>(v, p));
          return;
        case Primitive::kUInt16:
          raw(checked_int<std::uint16_t>(v, p));
          return;
        case Primitive::kInt32:
          raw(checked_int<std::int32_t>(v, p));
          return;
        case Primitive::kUInt32:
          raw(checked_int<std::uint32_t>(v, p));
          return;
        case Primitive::kInt64:
          raw(checked_int<std::int64_t>(v, p));
          return;
        case Primitive::kUInt64:
          raw(checked_int<std::uint64_t>(v, p));
          return;
        case Primitive::kFloat32: {
          const double d = v.as_float();
          if (std::isfinite(d) && std::fabs(d) > static_cast<double>(FLT_MAX))
            fail("value " + std::to_string(d) + " is out of range for float");
          raw(std::bit_cast<std::uint32_t>(static_cast<float>(d)));
          return;
        }
        case Primitive::kFloat64:
          raw(std::bit_cast<std::uint64_t>(v.as_float()));
          return;
      }
    } catch (const InvalidInput& e) {
      if (std::string_view(e.what()).starts_with(root_.ros_name() + ": field ")) throw;
      fail(std::string(idl_spelling(p)) + ": " + e.what());
    }
  }

  void write_element(const ElementType& e, const Value& v) {
    switch (e.kind) {
      case ElementType::Kind::kPrimitive:
        write_primitive(e.primitive, v);
        return;
      case ElementType::Kind::kStruct:
        write_struct(*e.struct_type, v);
        return;
      case ElementType::Kind::kString: {
        if (v.kind() != Value::Kind::kString)
          fail("expected a string, got a " + std::string(Value::kind_name(v.kind())));
        const std::string& s = v.as_string();
        if (s.find('\0') != std::string::npos) fail("string contains a NUL character");
        if (e.string_bound && s.size() > e.string_bound)
          fail("string of " + std::to_string(s.size()) + " characters exceeds its bound " +
               std::to_string(e.string_bound));
        if (s.size() >= 0xffffffffu) fail("string too long for CDR");
        raw(static_cast<std::uint32_t>(s.size() + 1));
        out_.insert(out_.end(), s.begin(), s.end());
        out_.push_back(0);
        return;
      }
    }
  }

  void write_elements(const Member& m, const Value& v) {
    if (v.kind() == Value::Kind::kBytes) {
      if (m.element.kind != ElementType::Kind::kPrimitive || m.element.primitive == Primitive::kBool ||
          is_floating(m.element.primitive))
        fail("bytes given for elements of type " + m.element.idl_name());
      if (bytes_element(m.element)) {
        out_.insert(out_.end(), v.as_bytes().begin(), v.as_bytes().end());
        return;
      }
      std::size_t i = 0;
      for (std::uint8_t b : v.as_bytes()) {
        path_.push(i++);
        write_primitive(m.element.primitive, Value(std::uint64_t{b}));
        path_.pop();
      }
      return;
    }
    const Value::List& list = v.as_list();
    if (m.element.kind == ElementType::Kind::kPrimitive)
      out_.reserve(out_.size() + 8 + list.size() * primitive_size(m.element.primitive));
    for (std::size_t i = 0; i < list.size(); ++i) {
      path_.push(i);
      write_element(m.element, list[i]);
      path_.pop();
    }
  }

  void write_member(const Member& m, const Value& v) {
    if (m.collection == Collection::kSingle) return write_element(m.element, v);
    if (v.kind() != Value::Kind::kList && v.kind() != Value::Kind::kBytes)
      fail("expected a list for " + m.idl_type() + ", got a " + std::string(Value::kind_name(v.kind())));
    const std::size_t n = v.size();
    const bool dheader = xcdr2_ && m.element.kind != ElementType::Kind::kPrimitive;
    std::size_t dheader_at = 0;
    if (dheader) {
      raw(std::uint32_t{0});  // patched below once the length is known
      dheader_at = out_.size() - 4;
    }
    if (m.collection == Collection::kArray) {
      if (n != m.length)
        fail("array " + m.idl_type() + " needs exactly " + std::to_string(m.length) + " elements, the value has " +
             std::to_string(n));
    } else {
      if (m.length && n > m.length)
        fail("sequence of " + std::to_string(n) + " elements exceeds its bound " + std::to_string(m.length));
      if (n > 0xffffffffu) fail("sequence too long for CDR");
      raw(static_cast<std::uint32_t>(n));
    }
    write_elements(m, v);
    if (dheader) {
      const std::size_t len = out_.size() - dheader_at - 4;
      if (len > 0xffffffffu) fail("collection too long for CDR");
      unsigned char b[4];
      const auto l32 = static_cast<std::uint32_t>(len);
      std::memcpy(b, &l32, 4);
      if (swap_) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
      std::memcpy(out_.data() + dheader_at, b, 4);
    }
  }

  const StructType& root_;
  bool swap_;
  std::size_t max_align_;
  bool xcdr2_;
  std::vector<std::uint8_t> out_;
  Path path_;
};

}  // namespace

std::size_t min_body_size(const StructType& type) {
  std::size_t total = 0;
  for (const Member& m : type.members()) {
    switch (m.collection) {
      case Collection::kSingle:
        total += min_element_size(m.element);
        break;
      case Collection::kArray:
        total += m.length * min_element_size(m.element);
        break;
      case Collection::kSequence:
        total += 4;
        break;
    }
  }
  return total;
}

Value decode_cdr(const StructType& type, std::span<const std::uint8_t> bytes, const DecodeOptions& options) {
  const HeaderInfo h = read_header(type, bytes);
  Reader r(type, bytes.subspan(4), h);
  Value v = r.read_struct<true>(type);
  r.finish(h.padding, options.allow_trailing_bytes);
  return v;
}

void validate_cdr(const StructType& type, std::span<const std::uint8_t> bytes, const DecodeOptions& options) {
  const HeaderInfo h = read_header(type, bytes);
  Reader r(type, bytes.subspan(4), h);
  r.read_struct<false>(type);
  r.finish(h.padding, options.allow_trailing_bytes);
}

std::vector<std::uint8_t> encode_cdr(const StructType& type, const Value& value, const EncodeOptions& options) {
  Writer w(type, options);
  w.write_struct(type, value);
  return w.take();
}

}  // namespace tactile::typesys
