// Every member form and alignment case of the subset (typesys_test/msg/AllTypes), byte for byte against
// the Fast DDS 2.9 generated code, both endiannesses.
#include <gtest/gtest.h>

#include <cstdio>

#include "alltypes.hpp"
#include "fastdds_codec.hpp"
#include "random_value.hpp"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/print.hpp"
#include "typesys_test/msg/AllTypesPubSubTypes.h"
#include "typesys_test/msg/InnerPubSubTypes.h"
#include "typesys_test/msg/StringArrayPubSubTypes.h"

using namespace tactile::typesys;
using namespace tactile::typesys::test;

TEST(TypesysAllTypesFastdds, BytesAreIdenticalToFastCdr) {
  const TypeRegistry& reg = alltypes_registry();
  const StructType& t = reg.at("typesys_test/msg/AllTypes");
  ASSERT_EQ(t.members().size(), 37u);
  const FastCodec all = codec<typesys_test::msg::AllTypes, typesys_test::msg::AllTypesPubSubType>();
  const FastCodec inner = codec<typesys_test::msg::Inner, typesys_test::msg::InnerPubSubType>();
  EXPECT_EQ(all.registered_name, t.dds_name());
  EXPECT_EQ(inner.registered_name, reg.at("typesys_test/msg/Inner").dds_name());
  for (std::size_t max_seq : {0u, 1u, 3u, 7u}) {
    RandomValues rnd(static_cast<std::uint32_t>(100 + max_seq), max_seq);
    for (int i = 0; i < 300; ++i) {
      const Value v = i == 0 ? Value::defaults(t) : rnd.of(t);
      for (bool big : {false, true}) {
        const Bytes ours = encode_cdr(t, v, {big ? Endian::kBig : Endian::kLittle});
        const Bytes theirs = all.reserialize(ours, big);
        if (theirs != ours) {
          std::string a, b;
          char buf[4];
          for (auto x : ours) std::snprintf(buf, sizeof buf, "%02x ", x), a += buf;
          for (auto x : theirs) std::snprintf(buf, sizeof buf, "%02x ", x), b += buf;
          std::string diff;
          try {
            const Value tv = decode_cdr(t, theirs);
            for (const Member& m : t.members())
              if (!(tv[m.name] == v[m.name])) diff += " " + m.name + " = " + to_json(tv)[m.name].dump();
          } catch (const std::exception& e) {
            diff = e.what();
          }
          FAIL() << "differs in:" << diff << "\nmax_seq " << max_seq << " value " << i << (big ? " BE" : " LE")
                 << "\nours   " << a << "\ntheirs " << b;
        }
        ASSERT_EQ(decode_cdr(t, ours), v);
      }
      const Value in = rnd.of(reg.at("typesys_test/msg/Inner"));
      const Bytes inner_bytes = encode_cdr(reg.at("typesys_test/msg/Inner"), in);
      ASSERT_EQ(inner.reserialize(inner_bytes, false), inner_bytes);
    }
  }
}

TEST(TypesysAllTypesFastdds, StringArraysSerializeAlikeButFastCdrMisreadsWhatFollows) {
  const StructType& t = alltypes_registry().at("typesys_test/msg/StringArray");
  typesys_test::msg::StringArray obj;
  obj.names({"ab", "c"});
  obj.tag(0xaa);
  obj.value(1.5);
  obj.small(-2);
  typesys_test::msg::StringArrayPubSubType pst;
  const Bytes theirs = serialize_fast(obj, pst.getSerializedSizeProvider(&obj)(), false);
  // Fast CDR's serializer and typesys agree, byte for byte, and typesys reads the values back.
  Value v = Value::defaults(t);
  v["names"] = Value::List{Value("ab"), Value("c")};
  v["tag"] = 0xaau;
  v["value"] = 1.5;
  v["small"] = -2;
  EXPECT_EQ(encode_cdr(t, v), theirs);
  EXPECT_EQ(decode_cdr(t, theirs), v);
  // Fast CDR's own deserializer does not read back what its serializer wrote here (Fast CDR 1.0.26):
  // reported, not asserted, so a fixed Fast CDR does not fail this test.
  const FastCodec c = codec<typesys_test::msg::StringArray, typesys_test::msg::StringArrayPubSubType>();
  const Bytes again = c.reserialize(theirs, false);
  std::printf("Fast CDR reads its own StringArray bytes back %s\n", again == theirs ? "correctly" : "WRONGLY");
}
