// Every member form and alignment case of the subset (typesys_test/msg/AllTypes), byte for byte against
// Cyclone DDS 0.10's CDR code with the idlc descriptor, XCDR1 and XCDR2, both endiannesses.
#include <gtest/gtest.h>

#include "alltypes.hpp"
#include "cyclone_codec.hpp"
#include "random_value.hpp"
#include "tactile/core/error.hpp"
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

TEST(TypesysAllTypesCyclone, CorruptionsCycloneRejectsAreRejectedAndNothingCrashes) {
  const StructType& t = alltypes_registry().at("typesys_test/msg/AllTypes");
  const dds_topic_descriptor_t* d = &typesys_test_msg_AllTypes_desc;
  RandomValues rnd(400, 4);
  std::size_t cyclone_rejected = 0, ours_rejected = 0;
  for (int i = 0; i < 1500; ++i) {
    const CdrVersion ver = i % 3 == 0 ? CdrVersion::kXcdr2 : CdrVersion::kXcdr1;
    const bool big = i % 2 == 1;
    Bytes b = encode_cdr(t, rnd.of(t), {big ? Endian::kBig : Endian::kLittle, ver});
    switch (i % 4) {
      case 0:
        b.resize(rnd.pick(4, b.size() - 1));
        break;  // truncated
      case 1:
        b[rnd.pick(4, b.size() - 1)] = static_cast<std::uint8_t>(rnd.pick(0, 255));
        break;
      case 2:  // a count or length field made large
        for (int k = 0; k < 4; ++k) b[rnd.pick(4, b.size() - 1)] = 0xff;
        break;
      default:  // random tail
        for (std::size_t k = rnd.pick(4, b.size() - 1); k < b.size(); ++k)
          b[k] = static_cast<std::uint8_t>(rnd.pick(0, 255));
    }
    const Bytes body(b.begin() + 4, b.end());
    const bool cyclone_ok = cyclone_reserialize(d, body, big, ver == CdrVersion::kXcdr1 ? kXcdr1 : kXcdr2).has_value();
    bool ours_ok = true;
    try {
      const Value v = decode_cdr(t, b);
      EXPECT_NO_THROW(validate_cdr(t, b));
    } catch (const tactile::InvalidInput& e) {
      ours_ok = false;
      EXPECT_EQ(std::string(e.what()).find("typesys_test/msg/AllTypes: "), 0u) << e.what();
      EXPECT_THROW(validate_cdr(t, b), tactile::InvalidInput);
    }
    if (!cyclone_ok) {
      ++cyclone_rejected;
      EXPECT_FALSE(ours_ok) << "Cyclone rejects corrupted message " << i << " that typesys accepts";
    }
    if (!ours_ok) ++ours_rejected;
  }
  EXPECT_GT(cyclone_rejected, 100u);
  EXPECT_GE(ours_rejected, cyclone_rejected);
}
