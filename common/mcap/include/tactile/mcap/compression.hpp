#pragma once
// Chunk compression: zstd frames and LZ4 frames, as MCAP's "zstd" and "lz4".
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/mcap/records.hpp"

namespace tactile::mcap {

/// Compresses src into dst (replacing its content). level: zstd level (1..19; <= 0 means 1) or LZ4
/// acceleration-free "fast" when 0 and HC levels when > 0. Compression::None copies.
void compress(Compression c, int level, const uint8_t* src, size_t size, std::vector<uint8_t>& dst);

/// Decompresses exactly expected_size bytes of the named compression ("", "zstd", "lz4") into dst.
/// Throws InvalidInput (with what, naming context) if the data is corrupt, decompresses to another
/// size, or the compression is unknown.
void decompress(std::string_view compression, const uint8_t* src, size_t size, uint64_t expected_size,
                std::vector<uint8_t>& dst, const std::string& context);

}  // namespace tactile::mcap
