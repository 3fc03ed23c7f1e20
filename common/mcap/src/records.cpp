#include "tactile/mcap/records.hpp"

#include <zlib.h>

#include <climits>
#include <concepts>
#include <type_traits>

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





namespace {

template <class T, class U>
concept Record = std::same_as<std::remove_const_t<T>, U>;

// The fields of the fixed-layout records in wire order (https://mcap.dev/spec): one list serves the encoder
// and the decoder, so the two cannot disagree. FIELD(x) hands the member and its name to the visitor.
#define FIELD(x) f(r.x, #x)
template <Record<Header> R, class F>
void fields(R& r, F&& f) { FIELD(profile); FIELD(library); }
template <Record<Footer> R, class F>
void fields(R& r, F&& f) { FIELD(summary_start); FIELD(summary_offset_start); FIELD(summary_crc); }
template <Record<Schema> R, class F>
void fields(R& r, F&& f) { FIELD(id); FIELD(name); FIELD(encoding); FIELD(data); }
template <Record<Channel> R, class F>
void fields(R& r, F&& f) { FIELD(id); FIELD(schema_id); FIELD(topic); FIELD(message_encoding); FIELD(metadata); }
template <Record<ChunkIndex> R, class F>
void fields(R& r, F&& f) {
  FIELD(message_start_time); FIELD(message_end_time); FIELD(chunk_start_offset); FIELD(chunk_length);
  FIELD(message_index_offsets); FIELD(message_index_length); FIELD(compression); FIELD(compressed_size);
  FIELD(uncompressed_size);
}
template <Record<Statistics> R, class F>
void fields(R& r, F&& f) {
  FIELD(message_count); FIELD(schema_count); FIELD(channel_count); FIELD(attachment_count); FIELD(metadata_count);
  FIELD(chunk_count); FIELD(message_start_time); FIELD(message_end_time); FIELD(channel_message_counts);
}
template <Record<Metadata> R, class F>
void fields(R& r, F&& f) { FIELD(name); FIELD(metadata); }
template <Record<MetadataIndex> R, class F>
void fields(R& r, F&& f) { FIELD(offset); FIELD(length); FIELD(name); }
template <Record<SummaryOffset> R, class F>
void fields(R& r, F&& f) { FIELD(group_opcode); FIELD(group_start); FIELD(group_length); }
#undef FIELD

template <class>
constexpr bool kUnsupported = false;

struct Put {
  ByteWriter& w;
  template <class T>
  void operator()(const T& v, const char*) {
    if constexpr (std::is_same_v<T, uint8_t>) w.u8(v);
    else if constexpr (std::is_same_v<T, uint16_t>) w.u16(v);
    else if constexpr (std::is_same_v<T, uint32_t>) w.u32(v);
    else if constexpr (std::is_same_v<T, uint64_t>) w.u64(v);
    else if constexpr (std::is_same_v<T, std::string>) w.str(v);
    else if constexpr (std::is_same_v<T, KeyValues>) w.kv(v);
    else if constexpr (std::is_same_v<T, std::map<uint16_t, uint64_t>>) w.map16_64(v);
    else static_assert(kUnsupported<T>, "no MCAP encoding for this field type");
  }
};

struct Get {
  Cursor& c;
  template <class T>
  void operator()(T& v, const char* name) {
    if constexpr (std::is_same_v<T, uint8_t>) v = c.u8();
    else if constexpr (std::is_same_v<T, uint16_t>) v = c.u16();
    else if constexpr (std::is_same_v<T, uint32_t>) v = c.u32();
    else if constexpr (std::is_same_v<T, uint64_t>) v = c.u64();
    else if constexpr (std::is_same_v<T, std::string>) v = c.str(name);
    else if constexpr (std::is_same_v<T, KeyValues>) v = c.kv(name);
    else if constexpr (std::is_same_v<T, std::map<uint16_t, uint64_t>>) v = c.map16_64(name);
    else static_assert(kUnsupported<T>, "no MCAP decoding for this field type");
  }
};

template <class R>
void put(ByteWriter& w, Opcode op, const R& r) {
  const size_t at = w.begin_record(op);
  fields(r, Put{w});
  w.end_record(at);
}

template <class R>
R get(Cursor& c) {
  R r;
  fields(r, Get{c});
  return r;
}

}  // namespace

void encode(ByteWriter& w, const Header& r) { put(w, Opcode::Header, r); }
void encode(ByteWriter& w, const Footer& r) { put(w, Opcode::Footer, r); }
void encode(ByteWriter& w, const Schema& r) { put(w, Opcode::Schema, r); }
void encode(ByteWriter& w, const Channel& r) { put(w, Opcode::Channel, r); }
void encode(ByteWriter& w, const ChunkIndex& r) { put(w, Opcode::ChunkIndex, r); }
void encode(ByteWriter& w, const Statistics& r) { put(w, Opcode::Statistics, r); }
void encode(ByteWriter& w, const Metadata& r) { put(w, Opcode::Metadata, r); }
void encode(ByteWriter& w, const MetadataIndex& r) { put(w, Opcode::MetadataIndex, r); }
void encode(ByteWriter& w, const SummaryOffset& r) { put(w, Opcode::SummaryOffset, r); }

Header decode_header(Cursor& c) { return get<Header>(c); }
Footer decode_footer(Cursor& c) { return get<Footer>(c); }
Schema decode_schema(Cursor& c) { return get<Schema>(c); }
Channel decode_channel(Cursor& c) { return get<Channel>(c); }
ChunkIndex decode_chunk_index(Cursor& c) { return get<ChunkIndex>(c); }
Statistics decode_statistics(Cursor& c) { return get<Statistics>(c); }
Metadata decode_metadata(Cursor& c) { return get<Metadata>(c); }
MetadataIndex decode_metadata_index(Cursor& c) { return get<MetadataIndex>(c); }
SummaryOffset decode_summary_offset(Cursor& c) { return get<SummaryOffset>(c); }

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






void encode_data_end(ByteWriter& w, uint32_t data_crc) {
  size_t at = w.begin_record(Opcode::DataEnd);
  w.u32(data_crc);
  w.end_record(at);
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






uint32_t decode_data_end(Cursor& c) { return c.u32(); }

}  // namespace detail
}  // namespace tactile::mcap
