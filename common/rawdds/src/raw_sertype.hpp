#pragma once
// A Cyclone sertype whose samples are opaque serialized bytes (keyless topics only).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <string>

namespace tactile::rawdds::detail {

/// The "application sample" of a raw topic as dds_write sees it: bytes including the encapsulation header.
struct RawBuffer {
  const uint8_t* data;
  uint32_t size;
};

/// A new sertype for the given wire type name; ownership passes to dds_create_topic_sertype.
ddsi_sertype* make_raw_sertype(const std::string& type_name);

}  // namespace tactile::rawdds::detail
