#include "tactile/typesys/cdr.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "random_value.hpp"
#include "tactile/core/error.hpp"
#include "tactile/typesys/registry.hpp"

using namespace tactile::typesys;
using Bytes = std::vector<std::uint8_t>;

namespace {

const StructType& type(const char* name) { return TypeRegistry::builtin().at(name); }

std::string error_of(const StructType& t, const Bytes& b) {
  try {
    decode_cdr(t, b);
  } catch (const tactile::InvalidInput& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(TypesysCdr, HeaderBytesAreExact) {
  const StructType& t = type("std_msgs/msg/Header");
  Value v = Value::defaults(t);
  v["stamp"]["sec"] = -2;
  v["stamp"]["nanosec"] = 7u;
  v["frame_id"] = "ab";
  const Bytes le = encode_cdr(t, v);
  EXPECT_EQ(le, (Bytes{0, 1, 0, 0, 0xfe, 0xff, 0xff, 0xff, 7, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0}));
  const Bytes be = encode_cdr(t, v, {Endian::kBig});
  EXPECT_EQ(be, (Bytes{0, 0, 0, 0, 0xff, 0xff, 0xff, 0xfe, 0, 0, 0, 7, 0, 0, 0, 3, 'a', 'b', 0}));
  EXPECT_EQ(decode_cdr(t, le), v);
  EXPECT_EQ(decode_cdr(t, be), v);
}

TEST(TypesysCdr, EightByteMembersAlignToEightInXcdr1AndFourInXcdr2) {
  const StructType& t = type("tactile_msgs/msg/DisplacementField");
  Value v = Value::defaults(t);
  v["header"]["frame_id"] = "abc";  // header ends at body offset 16
  v["sensor"] = "l";                // ends at 22: two padding bytes, frame_index at 24
  v["frame_index"] = std::uint64_t{0x0102030405060708};
  v["dx"] = Value::List{Value(1.5), Value(-2.0)};
  const Bytes b = encode_cdr(t, v);
  ASSERT_GT(b.size(), 4u + 32u);
  EXPECT_EQ(b[4 + 22], 0);
  EXPECT_EQ(b[4 + 23], 0);
  EXPECT_EQ(b[4 + 24], 8);
  EXPECT_EQ(b[4 + 31], 1);
  // rows, cols, four floats: 32..56; dx count at 56, elements at 60.
  std::uint32_t count = 0;
  std::memcpy(&count, &b[4 + 56], 4);
  EXPECT_EQ(count, 2u);
  float f = 0;
  std::memcpy(&f, &b[4 + 60], 4);
  EXPECT_EQ(f, 1.5f);
  EXPECT_EQ(decode_cdr(t, b), v);

  // Header ends at 17, sensor "" takes 20..25: frame_index at 32 in XCDR1, at 28 in XCDR2.
  v["sensor"] = "";
  v["header"]["frame_id"] = "abcd";
  const Bytes x1 = encode_cdr(t, v);
  const Bytes x2 = encode_cdr(t, v, {Endian::kLittle, CdrVersion::kXcdr2});
  EXPECT_EQ(x1[4 + 32], 8);
  EXPECT_EQ(x2[4 + 28], 8);
  EXPECT_EQ(x2[1], 7);
  EXPECT_EQ(x1.size(), x2.size() + 4);
  EXPECT_EQ(decode_cdr(t, x1), v);
  EXPECT_EQ(decode_cdr(t, x2), v);
}

TEST(TypesysCdr, RoundTripEveryTypeBothEndiansAndVersions) {
  test::RandomValues rnd(42);
  for (const StructType* t : TypeRegistry::builtin().types()) {
    for (int i = 0; i < 50; ++i) {
      const Value v = rnd.of(*t);
      for (Endian e : {Endian::kLittle, Endian::kBig}) {
        for (CdrVersion ver : {CdrVersion::kXcdr1, CdrVersion::kXcdr2}) {
          const Bytes b = encode_cdr(*t, v, {e, ver});
          const Value back = decode_cdr(*t, b);
          ASSERT_EQ(back, v) << t->ros_name();
          ASSERT_NO_THROW(validate_cdr(*t, b));
          ASSERT_EQ(encode_cdr(*t, back, {e, ver}), b) << t->ros_name();
        }
      }
    }
  }
}

TEST(TypesysCdr, DecodesZeroLengthStringsAndPaddingFromOtherWriters) {
  const StructType& t = type("std_msgs/msg/Header");
  // Length 0 for an empty string (some writers do this), then 3 bytes of padding as Cyclone adds.
  const Bytes b{0, 1, 0, 3, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const Value v = decode_cdr(t, b);
  EXPECT_EQ(v["frame_id"].as_string(), "");
  EXPECT_EQ(v["stamp"]["nanosec"].as_uint(), 2u);
}

TEST(TypesysCdr, EveryTruncationIsAnErrorWithThePath) {
  test::RandomValues rnd(7);
  for (const StructType* t : TypeRegistry::builtin().types()) {
    const Value v = rnd.of(*t);
    const Bytes full = encode_cdr(*t, v);
    for (std::size_t n = 0; n < full.size(); ++n) {
      const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      try {
        const Value got = decode_cdr(*t, cut);
        // Cutting only trailing alignment-free bytes can never give a complete message.
        ADD_FAILURE() << t->ros_name() << " decoded from " << n << " of " << full.size() << " bytes";
      } catch (const tactile::InvalidInput& e) {
        const std::string what = e.what();
        ASSERT_EQ(what.find(t->ros_name()), 0u) << what;
        if (n >= 4) {
          ASSERT_NE(what.find("field "), std::string::npos) << what;
        }
      }
    }
  }
}

TEST(TypesysCdr, OversizedCountsAreRejectedBeforeAllocating) {
  const StructType& t = type("sensor_msgs/msg/Image");
  Value v = Value::defaults(t);
  v["data"] = Value::Bytes{1, 2, 3};
  Bytes b = encode_cdr(t, v);
  // data count is the last uint32 before the 3 bytes.
  const std::size_t at = b.size() - 3 - 4;
  const std::uint32_t huge = 0xfffffff0u;
  std::memcpy(&b[at], &huge, 4);
  const std::string err = error_of(t, b);
  EXPECT_NE(err.find("field data"), std::string::npos) << err;
  EXPECT_NE(err.find("4294967280"), std::string::npos) << err;

  const StructType& d = type("tactile_msgs/msg/Diagnostics");
  Value dv = Value::defaults(d);
  Bytes db = encode_cdr(d, dv);
  const std::uint32_t many = 1u << 30;
  std::memcpy(&db[db.size() - 4], &many, 4);  // counters count: 2^30 structs of >= 12 bytes
  const std::string derr = error_of(d, db);
  EXPECT_NE(derr.find("field counters"), std::string::npos) << derr;

  // A string length beyond the end.
  const StructType& h = type("std_msgs/msg/Header");
  const Bytes hb{0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f, 'a', 0};
  const std::string herr = error_of(h, hb);
  EXPECT_NE(herr.find("field frame_id: string length 2147483647 exceeds"), std::string::npos) << herr;
}

TEST(TypesysCdr, MalformedContentIsRejected) {
  const StructType& h = type("std_msgs/msg/Header");
  EXPECT_NE(error_of(h, {0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 'a', 'b'}).find("lacks its NUL"),
            std::string::npos);
  EXPECT_NE(error_of(h, {0, 2, 0, 0, 1, 0, 0, 0}).find("PL_CDR"), std::string::npos);
  EXPECT_NE(error_of(h, {0, 9, 0, 0}).find("unsupported CDR encapsulation 00 09"), std::string::npos);
  EXPECT_NE(error_of(h, {0, 1}).find("too short"), std::string::npos);
  Bytes trailing{0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 0, 1, 2, 3, 4};
  EXPECT_NE(error_of(h, trailing).find("4 unexpected bytes"), std::string::npos);
  EXPECT_NO_THROW(decode_cdr(h, trailing, {.allow_trailing_bytes = true}));

  const StructType& c = type("tactile_msgs/msg/ContactState");
  Value cv = Value::defaults(c);
  Bytes cb = encode_cdr(c, cv);
  // in_contact follows header (8 + 4 + 1 = 13) and sensor (4 at 16, 1 byte) -> offset 21.
  ASSERT_EQ(cb[4 + 21], 0);
  cb[4 + 21] = 2;
  const std::string err = error_of(c, cb);
  EXPECT_NE(err.find("field in_contact: bool byte is 2"), std::string::npos) << err;
}

TEST(TypesysCdr, RandomBytesNeverCrash) {
  test::RandomValues rnd(99);
  std::size_t decoded = 0, rejected = 0;
  for (const StructType* t : TypeRegistry::builtin().types()) {
    for (int i = 0; i < 300; ++i) {
      Bytes b;
      if (i % 2 == 0) {
        // Valid message with random bytes flipped.
        b = encode_cdr(*t, rnd.of(*t));
        const std::size_t flips = rnd.pick(1, 4);
        for (std::size_t k = 0; k < flips; ++k)
          b[rnd.pick(4, b.size() - 1)] = static_cast<std::uint8_t>(rnd.pick(0, 255));
      } else {
        b.resize(rnd.pick(0, 200));
        for (auto& x : b) x = static_cast<std::uint8_t>(rnd.pick(0, 255));
        if (b.size() >= 4 && i % 4 == 1) b[0] = 0, b[1] = 1;
      }
      Value v;
      try {
        v = decode_cdr(*t, b);
      } catch (const tactile::InvalidInput&) {
        ++rejected;
        EXPECT_THROW(validate_cdr(*t, b), tactile::InvalidInput);
        continue;
      }
      ++decoded;
      EXPECT_NO_THROW(validate_cdr(*t, b));
      // Whatever decodes re-encodes to a value that decodes to the same, unless a string holds a NUL
      // (kept when decoding, refused when encoding: writers would cut the string there).
      try {
        EXPECT_EQ(decode_cdr(*t, encode_cdr(*t, v)), v);
      } catch (const tactile::InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("NUL"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_GT(decoded, 0u);
  EXPECT_GT(rejected, 0u);
}

TEST(TypesysCdr, EncodeChecksTheValueAgainstTheType) {
  const StructType& t = type("tactile_msgs/msg/ContactEvent");
  auto error = [&](const Value& v) {
    try {
      encode_cdr(t, v);
    } catch (const tactile::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  Value v = Value::defaults(t);
  EXPECT_NO_THROW(encode_cdr(t, v));
  Value w = v;
  w["class_id"] = 256;
  EXPECT_NE(error(w).find("field class_id: value 256 is out of range for uint8"), std::string::npos) << error(w);
  w = v;
  w["class_id"] = -1;
  EXPECT_NE(error(w).find("field class_id"), std::string::npos) << error(w);
  w = v;
  w["probabilities"].as_list().pop_back();
  EXPECT_NE(error(w).find("field probabilities: array float[7] needs exactly 7 elements"), std::string::npos)
      << error(w);
  w = v;
  w["probabilities"][3] = "x";
  EXPECT_NE(error(w).find("field probabilities[3]"), std::string::npos) << error(w);
  w = v;
  w["probabilities"][3] = 1e300;
  EXPECT_NE(error(w).find("out of range for float"), std::string::npos) << error(w);
  w = v;
  w["header"]["stamp"]["sec"] = std::int64_t{1} << 40;
  EXPECT_NE(error(w).find("field header.stamp.sec"), std::string::npos) << error(w);
  w = v;
  w["sensor"] = std::string("a\0b", 3);
  EXPECT_NE(error(w).find("NUL"), std::string::npos) << error(w);
  w = v;
  w["window_start"] = Value::defaults(type("std_msgs/msg/Header"));
  EXPECT_NE(error(w).find("field window_start: expected a builtin_interfaces/msg/Time value"), std::string::npos)
      << error(w);
  EXPECT_NE(error(Value(3)).find("expected a tactile_msgs/msg/ContactEvent struct"), std::string::npos);
}

TEST(TypesysCdr, MinBodySize) {
  EXPECT_EQ(min_body_size(type("builtin_interfaces/msg/Time")), 8u);
  EXPECT_EQ(min_body_size(type("std_msgs/msg/Header")), 12u);
  EXPECT_EQ(min_body_size(type("tactile_msgs/msg/Counter")), 12u);
}
