// Every member form and alignment case of the subset (typesys_test/msg/AllTypes), byte for byte against
// Cyclone DDS 0.10's CDR code with the idlc descriptor, XCDR1 and XCDR2, both endiannesses.
#include <gtest/gtest.h>

#include "alltypes.hpp"
#include "cyclone_codec.hpp"
#include "random_value.hpp"
#include "tactile/typesys/cdr.hpp"

extern "C" {
#include "typesys_test/msg/AllTypes.h"
#include "typesys_test/msg/StringArray.h"
}

using namespace tactile::typesys;
using namespace tactile::typesys::test;

TEST(TypesysAllTypesCyclone, BytesAreIdenticalToCyclone) {
  const StructType& t = alltypes_registry().at("typesys_test/msg/AllTypes");
  const dds_topic_descriptor_t* d = &typesys_test_msg_AllTypes_desc;
  EXPECT_EQ(std::string(d->m_typename), t.idl_name());
  for (std::size_t max_seq : {0u, 1u, 3u, 7u}) {
    RandomValues rnd(static_cast<std::uint32_t>(200 + max_seq), max_seq);
    for (int i = 0; i < 300; ++i) {
      const Value v = i == 0 ? Value::defaults(t) : rnd.of(t);
      for (CdrVersion ver : {CdrVersion::kXcdr1, CdrVersion::kXcdr2}) {
        for (bool big : {false, true}) {
          const Bytes ours = encode_cdr(t, v, {big ? Endian::kBig : Endian::kLittle, ver});
          const Bytes body(ours.begin() + 4, ours.end());
          const auto theirs = cyclone_reserialize(d, body, big, ver == CdrVersion::kXcdr1 ? kXcdr1 : kXcdr2);
          ASSERT_TRUE(theirs.has_value()) << "Cyclone rejected value " << i << " max_seq " << max_seq;
          ASSERT_EQ(*theirs, body) << "max_seq " << max_seq << " value " << i << (big ? " BE" : " LE")
                                   << (ver == CdrVersion::kXcdr1 ? " XCDR1" : " XCDR2");
          ASSERT_EQ(decode_cdr(t, ours), v);
        }
      }
    }
  }
}

TEST(TypesysAllTypesCyclone, StringArraysAreIdenticalToCyclone) {
  const StructType& t = alltypes_registry().at("typesys_test/msg/StringArray");
  RandomValues rnd(300);
  for (int i = 0; i < 300; ++i) {
    const Value v = rnd.of(t);
    for (CdrVersion ver : {CdrVersion::kXcdr1, CdrVersion::kXcdr2}) {
      for (bool big : {false, true}) {
        const Bytes ours = encode_cdr(t, v, {big ? Endian::kBig : Endian::kLittle, ver});
        const Bytes body(ours.begin() + 4, ours.end());
        const auto theirs = cyclone_reserialize(&typesys_test_msg_StringArray_desc, body, big,
                                                ver == CdrVersion::kXcdr1 ? kXcdr1 : kXcdr2);
        ASSERT_TRUE(theirs.has_value());
        ASSERT_EQ(*theirs, body) << i;
      }
    }
  }
}
