#include "tactile/rawdds/typed.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstddef>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>

#include "tactile/core/error.hpp"
#include "tactile/idl/cyclone_descriptors.hpp"

namespace tactile::rawdds {
namespace {

std::string wire_name(std::string_view ros) {
  const auto a = ros.find('/');
  const auto b = ros.rfind('/');
  return std::string(ros.substr(0, a)) + "::" + std::string(ros.substr(a + 1, b - a - 1)) + "::dds_::" +
         std::string(ros.substr(b + 1)) + "_";
}

// dds_topic_descriptor_t has const members, so a copy is made byte-wise and its name pointer patched.
struct Entry {
  std::string type_name;
  alignas(dds_topic_descriptor_t) unsigned char storage[sizeof(dds_topic_descriptor_t)];
  const dds_topic_descriptor_t* get() const { return reinterpret_cast<const dds_topic_descriptor_t*>(storage); }
};

}  // namespace

const dds_topic_descriptor_t* ros_descriptor(std::string_view ros_type) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<Entry>, std::less<>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(ros_type); it != cache.end()) return it->second->get();
  for (const auto& d : idl::cyclone_descriptors()) {
    if (d.ros_name != ros_type) continue;
    auto e = std::make_unique<Entry>();
    e->type_name = wire_name(ros_type);
    std::memcpy(e->storage, d.descriptor, sizeof(dds_topic_descriptor_t));
    const char* name = e->type_name.c_str();
    std::memcpy(e->storage + offsetof(dds_topic_descriptor_t, m_typename), &name, sizeof name);
    const auto* p = e->get();
    cache.emplace(std::string(ros_type), std::move(e));
    return p;
  }
  return nullptr;
}

std::vector<std::string> known_ros_types() {
  std::vector<std::string> v;
  for (const auto& d : idl::cyclone_descriptors()) v.emplace_back(d.ros_name);
  return v;
}

std::vector<uint8_t> serialize_sample(const dds_topic_descriptor_t* desc, const void* sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, CDR_ENC_VERSION_1);
  dds_stream_write(&os, static_cast<const char*>(sample), desc->m_ops);
  std::vector<uint8_t> out(4 + os.m_index);
  out[0] = 0x00;
  out[1] = 0x01;  // CDR_LE
  out[2] = out[3] = 0x00;
  std::memcpy(out.data() + 4, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return out;
}

void* deserialize_sample(const dds_topic_descriptor_t* desc, std::span<const uint8_t> payload) {
  if (payload.size() < 4 || payload[0] != 0x00 || payload[1] != 0x01) {
    throw InvalidInput("deserialize_sample expects XCDR1 little-endian data (encapsulation 00 01)");
  }
  void* sample = dds_alloc(desc->m_size);
  std::memset(sample, 0, desc->m_size);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(payload.size() - 4), payload.data() + 4, CDR_ENC_VERSION_1);
  dds_stream_read(&is, static_cast<char*>(sample), desc->m_ops);
  return sample;
}

}  // namespace tactile::rawdds
