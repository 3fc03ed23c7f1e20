#include "tactile/mcap/records.hpp"

#include <zlib.h>

#include <climits>

#include "bytes.hpp"
#include "tactile/mcap/crc32.hpp"

namespace tactile::mcap {

uint32_t crc32(const void* data, size_t size, uint32_t crc) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (size > 0) {
    uInt n = size > UINT_MAX / 2 ? UINT_MAX / 2 : static_cast<uInt>(size);
    c = ::crc32(c, p, n);
    p += n;
    size -= n;
  }
  return static_cast<uint32_t>(c);
}

std::string opcode_name(uint8_t op) {
  static const char* const names[] = {"0x00",       "Header",        "Footer",          "Schema",
                                      "Channel",    "Message",       "Chunk",           "MessageIndex",
                                      "ChunkIndex", "Attachment",    "AttachmentIndex", "Statistics",
                                      "Metadata",   "MetadataIndex", "SummaryOffset",   "DataEnd"};
  if (op < 16) return names[op];
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", op);
  return buf;
}

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::Zstd:
      return "zstd";
    case Compression::Lz4:
      return "lz4";
    case Compression::None:
      break;
  }
  return "";
}

Compression compression_from_name(std::string_view name) {
  if (name.empty() || name == "none") return Compression::None;
  if (name == "zstd") return Compression::Zstd;
  if (name == "lz4") return Compression::Lz4;
  throw InvalidInput("unknown compression '" + std::string(name) + "' (expected none, zstd or lz4)");
}

namespace detail {

void ByteWriter::kv(const KeyValues& m) {
  size_t at = size();
  u32(0);
  for (const auto& [k, v] : m) {
    str(k);
    str(v);
  }
  uint32_t len = static_cast<uint32_t>(size() - at - 4);
  std::vector<uint8_t> tmp;
  ByteWriter t(tmp);
  t.u32(len);
  std::memcpy(&out_[at], tmp.data(), 4);
}

void ByteWriter::map16_64(const std::map<uint16_t, uint64_t>& m) {
  u32(static_cast<uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) {
    u16(k);
    u64(v);
  }
}

KeyValues Cursor::kv(const char* field) {
  uint32_t len = u32();
  need(len, field);
  Cursor inner(p_ + pos_, len, what_ + " " + field);
  pos_ += len;
  KeyValues m;
  while (inner.remaining() > 0) {
    std::string k = inner.str("key");
    std::string v = inner.str("value");
    m[std::move(k)] = std::move(v);
  }
  return m;
}

std::map<uint16_t, uint64_t> Cursor::map16_64(const char* field) {
  uint32_t len = u32();
  need(len, field);
  if (len % 10 != 0) fail(std::string(field) + " has length " + std::to_string(len) + ", not a multiple of 10");
  std::map<uint16_t, uint64_t> m;
  for (uint32_t i = 0; i < len / 10; ++i) {
    uint16_t k = u16();
    m[k] = u64();
  }
  return m;
}

void encode(ByteWriter& w, const Header& h) {
  size_t at = w.begin_record(Opcode::Header);
  w.str(h.profile);
  w.str(h.library);
  w.end_record(at);
}

void encode(ByteWriter& w, const Footer& f) {
  size_t at = w.begin_record(Opcode::Footer);
  w.u64(f.summary_start);
  w.u64(f.summary_offset_start);
  w.u32(f.summary_crc);
  w.end_record(at);
}

void encode(ByteWriter& w, const Schema& s) {
  size_t at = w.begin_record(Opcode::Schema);
  w.u16(s.id);
  w.str(s.name);
  w.str(s.encoding);
  w.str(s.data);
  w.end_record(at);
}

void encode(ByteWriter& w, const Channel& c) {
  size_t at = w.begin_record(Opcode::Channel);
  w.u16(c.id);
  w.u16(c.schema_id);
  w.str(c.topic);
  w.str(c.message_encoding);
  w.kv(c.metadata);
  w.end_record(at);
}

void encode_message(ByteWriter& w, uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                    const void* data, size_t size) {
  w.u8(static_cast<uint8_t>(Opcode::Message));
  w.u64(2 + 4 + 8 + 8 + size);
  w.u16(channel_id);
  w.u32(sequence);
  w.u64(log_time);
  w.u64(publish_time);
  w.bytes(data, size);
}

void encode(ByteWriter& w, const MessageIndex& m) {
  size_t at = w.begin_record(Opcode::MessageIndex);
  w.u16(m.channel_id);
  w.u32(static_cast<uint32_t>(m.records.size() * 16));
  for (const auto& [t, off] : m.records) {
    w.u64(t);
    w.u64(off);
  }
  w.end_record(at);
}

void encode(ByteWriter& w, const ChunkIndex& c) {
  size_t at = w.begin_record(Opcode::ChunkIndex);
  w.u64(c.message_start_time);
  w.u64(c.message_end_time);
  w.u64(c.chunk_start_offset);
  w.u64(c.chunk_length);
  w.map16_64(c.message_index_offsets);
  w.u64(c.message_index_length);
  w.str(c.compression);
  w.u64(c.compressed_size);
  w.u64(c.uncompressed_size);
  w.end_record(at);
}

void encode(ByteWriter& w, const Statistics& s) {
  size_t at = w.begin_record(Opcode::Statistics);
  w.u64(s.message_count);
  w.u16(s.schema_count);
  w.u32(s.channel_count);
  w.u32(s.attachment_count);
  w.u32(s.metadata_count);
  w.u32(s.chunk_count);
  w.u64(s.message_start_time);
  w.u64(s.message_end_time);
  w.map16_64(s.channel_message_counts);
  w.end_record(at);
}

void encode(ByteWriter& w, const Metadata& m) {
  size_t at = w.begin_record(Opcode::Metadata);
  w.str(m.name);
  w.kv(m.metadata);
  w.end_record(at);
}

void encode(ByteWriter& w, const MetadataIndex& m) {
  size_t at = w.begin_record(Opcode::MetadataIndex);
  w.u64(m.offset);
  w.u64(m.length);
  w.str(m.name);
  w.end_record(at);
}

void encode(ByteWriter& w, const SummaryOffset& s) {
  size_t at = w.begin_record(Opcode::SummaryOffset);
  w.u8(s.group_opcode);
  w.u64(s.group_start);
  w.u64(s.group_length);
  w.end_record(at);
}

void encode_data_end(ByteWriter& w, uint32_t data_crc) {
  size_t at = w.begin_record(Opcode::DataEnd);
  w.u32(data_crc);
  w.end_record(at);
}

Header decode_header(Cursor& c) {
  Header h;
  h.profile = c.str("profile");
  h.library = c.str("library");
  return h;
}

Footer decode_footer(Cursor& c) {
  Footer f;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.summary_crc = c.u32();
  return f;
}

Schema decode_schema(Cursor& c) {
  Schema s;
  s.id = c.u16();
  s.name = c.str("name");
  s.encoding = c.str("encoding");
  s.data = std::string(c.bytes32("data"));
  return s;
}

Channel decode_channel(Cursor& c) {
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str("topic");
  ch.message_encoding = c.str("message_encoding");
  ch.metadata = c.kv("metadata");
  return ch;
}

MessageView decode_message(Cursor& c) {
  MessageView m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.here();
  m.size = c.remaining();
  return m;
}

ChunkInfo decode_chunk(Cursor& c, std::string_view& records) {
  ChunkInfo k;
  k.message_start_time = c.u64();
  k.message_end_time = c.u64();
  k.uncompressed_size = c.u64();
  k.uncompressed_crc = c.u32();
  k.compression = c.str("compression");
  records = c.bytes64("records");
  k.compressed_size = records.size();
  return k;
}

MessageIndex decode_message_index(Cursor& c) {
  MessageIndex m;
  m.channel_id = c.u16();
  uint32_t len = c.u32();
  c.need(len, "records");
  if (len % 16 != 0) c.fail("message index records length " + std::to_string(len) + " is not a multiple of 16");
  m.records.reserve(len / 16);
  for (uint32_t i = 0; i < len / 16; ++i) {
    uint64_t t = c.u64();
    m.records.emplace_back(t, c.u64());
  }
  return m;
}

ChunkIndex decode_chunk_index(Cursor& c) {
  ChunkIndex k;
  k.message_start_time = c.u64();
  k.message_end_time = c.u64();
  k.chunk_start_offset = c.u64();
  k.chunk_length = c.u64();
  k.message_index_offsets = c.map16_64("message_index_offsets");
  k.message_index_length = c.u64();
  k.compression = c.str("compression");
  k.compressed_size = c.u64();
  k.uncompressed_size = c.u64();
  return k;
}

Statistics decode_statistics(Cursor& c) {
  Statistics s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  s.channel_message_counts = c.map16_64("channel_message_counts");
  return s;
}

Metadata decode_metadata(Cursor& c) {
  Metadata m;
  m.name = c.str("name");
  m.metadata = c.kv("metadata");
  return m;
}

MetadataIndex decode_metadata_index(Cursor& c) {
  MetadataIndex m;
  m.offset = c.u64();
  m.length = c.u64();
  m.name = c.str("name");
  return m;
}

SummaryOffset decode_summary_offset(Cursor& c) {
  SummaryOffset s;
  s.group_opcode = c.u8();
  s.group_start = c.u64();
  s.group_length = c.u64();
  return s;
}

uint32_t decode_data_end(Cursor& c) { return c.u32(); }

}  // namespace detail
}  // namespace tactile::mcap
