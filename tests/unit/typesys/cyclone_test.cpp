// Byte-exact comparison with Cyclone DDS 0.10 (idlc generated descriptors, its CDR stream code, no
// participant needed): bytes encoded by typesys are validated (dds_stream_normalize_data), read into the
// generated C struct (dds_stream_read) and written again (dds_stream_writeLE/BE, XCDR1); the result must be
// the same body bytes, for every type, both endiannesses and many random values.
#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstring>

#include "random_value.hpp"
#include "tactile/core/error.hpp"
#include "tactile/idl/cyclone_descriptors.hpp"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/registry.hpp"

using namespace tactile::typesys;
using Bytes = std::vector<std::uint8_t>;

namespace {

constexpr std::uint32_t kXcdr1 = 1;

const dds_topic_descriptor_t* descriptor(const std::string& ros_name) {
  for (const auto& d : tactile::idl::cyclone_descriptors())
    if (d.ros_name == ros_name) return d.descriptor;
  return nullptr;
}

// Cyclone's view of a body: normalize (validate, swap to native), read into a sample, write again.
// Returns nullopt when Cyclone rejects the bytes.
std::optional<Bytes> cyclone_reserialize(const dds_topic_descriptor_t* desc, const Bytes& body, bool big_endian) {
  std::vector<char> work(body.begin(), body.end());
  std::uint32_t off = 0;
  const bool bswap = big_endian != (DDSRT_ENDIAN == DDSRT_BIG_ENDIAN);
  if (!dds_stream_normalize_data(work.data(), &off, static_cast<std::uint32_t>(work.size()), bswap, kXcdr1,
                                 desc->m_ops))
    return std::nullopt;
  void* sample = dds_alloc(desc->m_size);
  std::memset(sample, 0, desc->m_size);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(work.size()), work.data(), kXcdr1);
  dds_stream_read(&is, static_cast<char*>(sample), desc->m_ops);
  Bytes out;
  if (big_endian) {
    dds_ostreamBE_t os;
    dds_ostreamBE_init(&os, 0, kXcdr1);
    dds_stream_writeBE(&os, static_cast<const char*>(sample), desc->m_ops);
    out.assign(os.x.m_buffer, os.x.m_buffer + os.x.m_index);
    dds_ostreamBE_fini(&os);
  } else {
    dds_ostreamLE_t os;
    dds_ostreamLE_init(&os, 0, kXcdr1);
    dds_stream_writeLE(&os, static_cast<const char*>(sample), desc->m_ops);
    out.assign(os.x.m_buffer, os.x.m_buffer + os.x.m_index);
    dds_ostreamLE_fini(&os);
  }
  dds_istream_fini(&is);
  dds_stream_free_sample(sample, desc->m_ops);
  dds_free(sample);
  return out;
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
  EXPECT_EQ(compared, 14u * 200u * 2u);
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
