#pragma once
// MCAP records (https://mcap.dev/spec, major version 0) as plain C++ values, and their byte layout.
// Everything is little-endian; strings are uint32-length-prefixed UTF-8; maps and arrays carry a uint32
// byte length before their entries.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace tactile::mcap {

/// The 8 bytes every MCAP file starts and ends with: 0x89 "MCAP" '0' "\r\n".
constexpr std::array<uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
/// Bytes before a record's content: opcode (1) + content length (8).
constexpr uint64_t kRecordPrefix = 9;
/// Footer content: summary_start (8) + summary_offset_start (8) + summary_crc (4).
constexpr uint64_t kFooterContent = 20;
/// Footer record + trailing magic: what a reader takes off the end of an indexed file.
constexpr uint64_t kFooterAndMagic = kRecordPrefix + kFooterContent + kMagic.size();

enum class Opcode : uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};
/// "Schema", "Chunk", ... or "0x83" for opcodes this library does not know.
std::string opcode_name(uint8_t op);

/// Chunk compression. The names on disk are "", "zstd", "lz4" (LZ4 frame format).
enum class Compression { None, Zstd, Lz4 };
std::string_view compression_name(Compression c);
/// "none"/"" -> None, "zstd", "lz4"; throws InvalidInput naming the value otherwise.
Compression compression_from_name(std::string_view name);

using KeyValues = std::map<std::string, std::string>;

struct Header {
  std::string profile;  ///< "ros2" for this project's files
  std::string library;  ///< free text naming the writer
  bool operator==(const Header&) const = default;
};

struct Footer {
  uint64_t summary_start = 0;         ///< offset of the first summary record, 0 if none
  uint64_t summary_offset_start = 0;  ///< offset of the first Summary Offset record, 0 if none
  uint32_t summary_crc = 0;           ///< CRC32 from summary_start through summary_offset_start; 0 = none
  bool operator==(const Footer&) const = default;
};

struct Schema {
  uint16_t id = 0;       ///< never 0
  std::string name;      ///< "sensor_msgs/msg/Image"
  std::string encoding;  ///< "ros2msg"
  std::string data;      ///< the schema text (bytes)
  bool operator==(const Schema&) const = default;
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  ///< 0 = no schema
  std::string topic;
  std::string message_encoding;  ///< "cdr"
  KeyValues metadata;            ///< "offered_qos_profiles" for ros2
  bool operator==(const Channel&) const = default;
};

/// A message as read: data points into the reader's buffer and is valid until the next message.
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      ///< ns; receive time for this project's recordings
  uint64_t publish_time = 0;  ///< ns; the writer's source timestamp
  const uint8_t* data = nullptr;
  size_t size = 0;
  std::string_view bytes() const { return {reinterpret_cast<const char*>(data), size}; }
};

/// A Chunk record without its payload.
struct ChunkInfo {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  uint64_t compressed_size = 0;  ///< length of the records field
};

struct MessageIndex {
  uint16_t channel_id = 0;
  std::vector<std::pair<uint64_t, uint64_t>> records;  ///< (log_time, offset in the uncompressed chunk)
  bool operator==(const MessageIndex&) const = default;
};

struct ChunkIndex {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;  ///< whole record, opcode and length included
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
  bool operator==(const ChunkIndex&) const = default;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
  bool operator==(const Statistics&) const = default;
};

struct Metadata {
  std::string name;
  KeyValues metadata;
  bool operator==(const Metadata&) const = default;
};

struct MetadataIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  std::string name;
};

struct SummaryOffset {
  uint8_t group_opcode = 0;
  uint64_t group_start = 0;
  uint64_t group_length = 0;
};

}  // namespace tactile::mcap
