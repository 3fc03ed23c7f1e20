#pragma once
// Reserialization through Cyclone DDS 0.10's CDR stream code with idlc descriptors (no participant), for the
// byte-exact tests.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

namespace tactile::typesys::test {

using Bytes = std::vector<std::uint8_t>;

constexpr std::uint32_t kXcdr1 = 1;
constexpr std::uint32_t kXcdr2 = 2;

// Cyclone's view of a body: normalize (validate, swap to native), read into a sample, write again.
// Returns nullopt when Cyclone rejects the bytes.
inline std::optional<Bytes> cyclone_reserialize(const dds_topic_descriptor_t* desc, const Bytes& body, bool big_endian,
                                                std::uint32_t xcdr = kXcdr1) {
  std::vector<char> work(body.begin(), body.end());
  std::uint32_t off = 0;
  const bool bswap = big_endian != (DDSRT_ENDIAN == DDSRT_BIG_ENDIAN);
  if (!dds_stream_normalize_data(work.data(), &off, static_cast<std::uint32_t>(work.size()), bswap, xcdr, desc->m_ops))
    return std::nullopt;
  void* sample = dds_alloc(desc->m_size);
  std::memset(sample, 0, desc->m_size);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(work.size()), work.data(), xcdr);
  dds_stream_read(&is, static_cast<char*>(sample), desc->m_ops);
  Bytes out;
  if (big_endian) {
    dds_ostreamBE_t os;
    dds_ostreamBE_init(&os, 0, xcdr);
    dds_stream_writeBE(&os, static_cast<const char*>(sample), desc->m_ops);
    out.assign(os.x.m_buffer, os.x.m_buffer + os.x.m_index);
    dds_ostreamBE_fini(&os);
  } else {
    dds_ostreamLE_t os;
    dds_ostreamLE_init(&os, 0, xcdr);
    dds_stream_writeLE(&os, static_cast<const char*>(sample), desc->m_ops);
    out.assign(os.x.m_buffer, os.x.m_buffer + os.x.m_index);
    dds_ostreamLE_fini(&os);
  }
  dds_istream_fini(&is);
  dds_stream_free_sample(sample, desc->m_ops);
  dds_free(sample);
  return out;
}

}  // namespace tactile::typesys::test
