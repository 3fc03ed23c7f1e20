// Byte-exact comparison with Cyclone DDS 0.10 (idlc generated descriptors, its CDR stream code, no
// participant needed): bytes encoded by typesys are validated (dds_stream_normalize_data), read into the
// generated C struct (dds_stream_read) and written again (dds_stream_writeLE/BE, XCDR1); the result must be
// the same body bytes, for every type, both endiannesses and many random values.
#include <gtest/gtest.h>

#include "cyclone_codec.hpp"
#include "random_value.hpp"
#include "tactile/core/error.hpp"
#include "tactile/idl/cyclone_descriptors.hpp"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/registry.hpp"

using namespace tactile::typesys;
using namespace tactile::typesys::test;

namespace {

const dds_topic_descriptor_t* descriptor(const std::string& ros_name) {
  for (const auto& d : tactile::idl::cyclone_descriptors())
    if (d.ros_name == ros_name) return d.descriptor;
  return nullptr;
}

}  // namespace

TEST(TypesysCyclone, EveryTypeHasADescriptor) {
  for (const StructType* t : TypeRegistry::builtin().types()) {
    const dds_topic_descriptor_t* d = descriptor(t->ros_name());
    ASSERT_NE(d, nullptr) << t->ros_name();
    EXPECT_EQ(std::string(d->m_typename), t->idl_name());
  }
}

TEST(TypesysCyclone, BytesAreIdenticalToCycloneForRandomValues) {
  test::RandomValues rnd(10);
  std::size_t compared = 0;
  for (const StructType* t : TypeRegistry::builtin().types()) {
    const dds_topic_descriptor_t* d = descriptor(t->ros_name());
    ASSERT_NE(d, nullptr);
    for (int i = 0; i < 200; ++i) {
      const Value v = rnd.of(*t);
      for (bool big : {false, true}) {
        const Bytes ours = encode_cdr(*t, v, {big ? Endian::kBig : Endian::kLittle});
        const Bytes body(ours.begin() + 4, ours.end());
        const auto theirs = cyclone_reserialize(d, body, big);
        ASSERT_TRUE(theirs.has_value()) << t->ros_name() << ": Cyclone rejected our bytes";
        ASSERT_EQ(body, *theirs) << t->ros_name() << (big ? " big" : " little") << " endian, value " << i;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 15u * 200u * 2u);
}

TEST(TypesysCyclone, Xcdr2BytesAreIdenticalToCyclone) {
  // PLAIN_CDR2 of final types: 8-byte values aligned to 4, DHEADERs before collections of strings/structs.
  test::RandomValues rnd(12);
  for (const StructType* t : TypeRegistry::builtin().types()) {
    const dds_topic_descriptor_t* d = descriptor(t->ros_name());
    for (int i = 0; i < 100; ++i) {
      const Value v = rnd.of(*t);
      for (bool big : {false, true}) {
        const Bytes ours = encode_cdr(*t, v, {big ? Endian::kBig : Endian::kLittle, CdrVersion::kXcdr2});
        ASSERT_EQ(ours[1], big ? 6 : 7);
        const Bytes body(ours.begin() + 4, ours.end());
        const auto theirs = cyclone_reserialize(d, body, big, kXcdr2);
        ASSERT_TRUE(theirs.has_value()) << t->ros_name() << ": Cyclone rejected our XCDR2 bytes";
        ASSERT_EQ(body, *theirs) << t->ros_name() << (big ? " big" : " little") << " endian, value " << i;
      }
    }
  }
}

TEST(TypesysCyclone, AgreesWithCycloneOnWhatIsMalformed) {
  // Random corruptions of valid messages: whenever Cyclone's validator rejects the bytes typesys must
  // reject them too (typesys is stricter about trailing bytes, so the converse is not required).
  test::RandomValues rnd(11);
  std::size_t both_rejected = 0;
  for (const StructType* t : TypeRegistry::builtin().types()) {
    const dds_topic_descriptor_t* d = descriptor(t->ros_name());
    for (int i = 0; i < 200; ++i) {
      Bytes b = encode_cdr(*t, rnd.of(*t));
      if (i % 2) {
        b.resize(rnd.pick(4, b.size() - 1));
      } else {
        b[rnd.pick(4, b.size() - 1)] = static_cast<std::uint8_t>(rnd.pick(0, 255));
      }
      const Bytes body(b.begin() + 4, b.end());
      const bool cyclone_ok = cyclone_reserialize(d, body, false).has_value();
      bool ours_ok = true;
      try {
        validate_cdr(*t, b);
      } catch (const tactile::InvalidInput&) {
        ours_ok = false;
      }
      if (!cyclone_ok) {
        EXPECT_FALSE(ours_ok) << t->ros_name() << ": Cyclone rejects bytes typesys accepts (case " << i << ")";
        ++both_rejected;
      }
    }
  }
  EXPECT_GT(both_rejected, 0u);
}
