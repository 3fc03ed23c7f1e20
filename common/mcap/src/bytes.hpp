#pragma once
// Little-endian encoding and bounds-checked decoding of MCAP fields (internal).
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/core/error.hpp"
#include "tactile/mcap/records.hpp"

namespace tactile::mcap::detail {

/// Appends fields to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { le(v, 2); }
  void u32(uint32_t v) { le(v, 4); }
  void u64(uint64_t v) { le(v, 8); }
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  void str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void kv(const KeyValues& m);
  void map16_64(const std::map<uint16_t, uint64_t>& m);
  /// Starts a record: opcode and a length placeholder; returns the position to give end_record().
  size_t begin_record(Opcode op) {
    u8(static_cast<uint8_t>(op));
    size_t at = out_.size();
    u64(0);
    return at;
  }
  void end_record(size_t at) {
    uint64_t len = out_.size() - at - 8;
    for (int i = 0; i < 8; ++i) out_[at + i] = static_cast<uint8_t>(len >> (8 * i));
  }
  size_t size() const { return out_.size(); }

 private:
  void le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t>& out_;
};

inline uint64_t load_le(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

/// Reads fields from a bounded span; every overrun throws InvalidInput naming what and where.
class Cursor {
 public:
  /// what: e.g. "Channel record at offset 1234 of run.mcap"
  Cursor(const uint8_t* p, size_t n, std::string what) : p_(p), n_(n), what_(std::move(what)) {}
  uint8_t u8() { return static_cast<uint8_t>(take(1, "uint8")); }
  uint16_t u16() { return static_cast<uint16_t>(take(2, "uint16")); }
  uint32_t u32() { return static_cast<uint32_t>(take(4, "uint32")); }
  uint64_t u64() { return take(8, "uint64"); }
  std::string str(const char* field) {
    uint32_t len = u32();
    need(len, field);
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  /// A uint32 length-prefixed span; returns its start and size.
  std::string_view bytes32(const char* field) {
    uint32_t len = u32();
    need(len, field);
    std::string_view s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  std::string_view bytes64(const char* field) {
    uint64_t len = u64();
    need(len, field);
    std::string_view s(reinterpret_cast<const char*>(p_ + pos_), static_cast<size_t>(len));
    pos_ += static_cast<size_t>(len);
    return s;
  }
  KeyValues kv(const char* field);
  std::map<uint16_t, uint64_t> map16_64(const char* field);
  size_t pos() const { return pos_; }
  size_t remaining() const { return n_ - pos_; }
  const uint8_t* here() const { return p_ + pos_; }
  void skip(size_t n, const char* field) {
    need(n, field);
    pos_ += n;
  }
  [[noreturn]] void fail(const std::string& msg) const {
    throw InvalidInput(what_ + ": " + msg + " (at byte " + std::to_string(pos_) + " of " + std::to_string(n_) + ")");
  }
  void need(uint64_t n, const char* field) const {
    if (n > n_ - pos_) {
      fail(std::string(field) + " needs " + std::to_string(n) + " bytes but only " + std::to_string(n_ - pos_) +
           " remain");
    }
  }

 private:
  uint64_t take(int n, const char* type) {
    need(static_cast<uint64_t>(n), type);
    uint64_t v = load_le(p_ + pos_, n);
    pos_ += static_cast<size_t>(n);
    return v;
  }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  std::string what_;
};

// Encoders: each appends a whole record (opcode, length, content).
void encode(ByteWriter& w, const Header& h);
void encode(ByteWriter& w, const Footer& f);
void encode(ByteWriter& w, const Schema& s);
void encode(ByteWriter& w, const Channel& c);
void encode_message(ByteWriter& w, uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                    const void* data, size_t size);
void encode(ByteWriter& w, const MessageIndex& m);
void encode(ByteWriter& w, const ChunkIndex& c);
void encode(ByteWriter& w, const Statistics& s);
void encode(ByteWriter& w, const Metadata& m);
void encode(ByteWriter& w, const MetadataIndex& m);
void encode(ByteWriter& w, const SummaryOffset& s);
void encode_data_end(ByteWriter& w, uint32_t data_crc);

// Decoders of a record's content (after opcode and length).
Header decode_header(Cursor& c);
Footer decode_footer(Cursor& c);
Schema decode_schema(Cursor& c);
Channel decode_channel(Cursor& c);
MessageView decode_message(Cursor& c);
/// Chunk fields; records is set to the (compressed) records span.
ChunkInfo decode_chunk(Cursor& c, std::string_view& records);
MessageIndex decode_message_index(Cursor& c);
ChunkIndex decode_chunk_index(Cursor& c);
Statistics decode_statistics(Cursor& c);
Metadata decode_metadata(Cursor& c);
MetadataIndex decode_metadata_index(Cursor& c);
SummaryOffset decode_summary_offset(Cursor& c);
uint32_t decode_data_end(Cursor& c);

/// Largest uncompressed chunk this library accepts (protects against absurd sizes in corrupt files).
constexpr uint64_t kMaxChunkBytes = uint64_t{2} << 30;

}  // namespace tactile::mcap::detail
