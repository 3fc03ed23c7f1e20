#pragma once
// CRC-32 (IEEE 802.3, reflected, as zlib and MCAP use it).
#include <cstddef>
#include <cstdint>

namespace tactile::mcap {

/// CRC32 of data; pass the previous result as crc to continue a running checksum (start with 0).
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace tactile::mcap
