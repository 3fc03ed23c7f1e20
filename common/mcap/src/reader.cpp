#include "tactile/mcap/reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <queue>

#include "bytes.hpp"
#include "tactile/mcap/compression.hpp"
#include "tactile/mcap/crc32.hpp"

namespace tactile::mcap {

using detail::Cursor;

namespace {

class FileSource final : public Source {
 public:
  explicit FileSource(std::string path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw IoError("cannot open " + path_ + ": " + std::strerror(errno));
    struct stat sb {};
    if (::fstat(fd_, &sb) != 0) {
      int e = errno;
      ::close(fd_);
      throw IoError("cannot stat " + path_ + ": " + std::strerror(e));
    }
    if (!S_ISREG(sb.st_mode)) {
      ::close(fd_);
      throw IoError(path_ + " is not a regular file");
    }
    size_ = static_cast<uint64_t>(sb.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  uint64_t size() const override { return size_; }
  const std::string& name() const override { return path_; }
  void read(uint64_t offset, void* dst, size_t n) const override {
    auto* p = static_cast<uint8_t*>(dst);
    size_t done = 0;
    while (done < n) {
      ssize_t r = ::pread(fd_, p + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0) {
        if (errno == EINTR) continue;
        throw IoError("cannot read " + path_ + " at offset " + std::to_string(offset + done) + ": " +
                      std::strerror(errno));
      }
      if (r == 0) {
        throw IoError("unexpected end of " + path_ + " at offset " + std::to_string(offset + done) +
                      " (did the file shrink while being read?)");
      }
      done += static_cast<size_t>(r);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

class MemorySource final : public Source {
 public:
  MemorySource(std::string bytes, std::string name) : bytes_(std::move(bytes)), name_(std::move(name)) {}
  uint64_t size() const override { return bytes_.size(); }
  const std::string& name() const override { return name_; }
  void read(uint64_t offset, void* dst, size_t n) const override {
    if (offset > bytes_.size() || n > bytes_.size() - offset) {
      throw IoError("read past the end of " + name_ + " at offset " + std::to_string(offset));
    }
    std::memcpy(dst, bytes_.data() + offset, n);
  }

 private:
  std::string bytes_;
  std::string name_;
};

std::string at(const std::string& file, uint64_t offset) { return file + " at offset " + std::to_string(offset); }

}  // namespace

std::unique_ptr<Source> Source::file(const std::string& path) { return std::make_unique<FileSource>(path); }
std::unique_ptr<Source> Source::memory(std::string bytes, std::string name) {
  return std::make_unique<MemorySource>(std::move(bytes), std::move(name));
}

struct Reader::Impl {
  std::unique_ptr<Source> src;
  Header header;
  uint64_t header_end = 0;
  uint32_t header_crc = 0;  // CRC of magic + header record, the start of the data section
  std::optional<Summary> summary;

  const std::string& name() const { return src->name(); }

  [[noreturn]] void fail(uint64_t offset, const std::string& msg) const {
    throw InvalidInput(at(name(), offset) + ": " + msg);
  }

  /// Reads a record prefix at pos and checks that the whole record lies inside [pos, limit).
  std::pair<uint8_t, uint64_t> prefix(uint64_t pos, uint64_t limit, const char* where) const {
    if (pos > limit || limit - pos < kRecordPrefix) {
      fail(pos, std::string("truncated ") + where + ": a record needs 9 bytes, " +
                    std::to_string(pos > limit ? 0 : limit - pos) + " remain");
    }
    uint8_t p[9];
    src->read(pos, p, 9);
    uint64_t len = detail::load_le(p + 1, 8);
    if (len > limit - pos - kRecordPrefix) {
      fail(pos, "truncated " + std::string(where) + ": " + opcode_name(p[0]) + " record declares " +
                    std::to_string(len) + " bytes, only " + std::to_string(limit - pos - kRecordPrefix) + " remain");
    }
    return {p[0], len};
  }

  void open() {
    uint64_t size = src->size();
    if (size < kMagic.size()) fail(0, "too short for an MCAP file (" + std::to_string(size) + " bytes)");
    uint8_t m[8];
    src->read(0, m, 8);
    if (!std::equal(m, m + 8, kMagic.begin())) fail(0, "not an MCAP file (bad magic)");
    auto [op, len] = prefix(8, size, "header");
    if (op != static_cast<uint8_t>(Opcode::Header)) fail(8, "first record is " + opcode_name(op) + ", not Header");
    std::vector<uint8_t> buf(kMagic.size() + kRecordPrefix + len);
    src->read(0, buf.data(), buf.size());
    Cursor c(buf.data() + 17, len, "Header record of " + name());
    header = detail::decode_header(c);
    header_end = buf.size();
    header_crc = crc32(buf.data(), buf.size());
  }

  void read_summary() {
    uint64_t size = src->size();
    if (size < header_end + kFooterAndMagic) {
      fail(size, "no footer: the file ends after " + std::to_string(size) + " bytes (truncated? try recover)");
    }
    uint8_t tail[kFooterAndMagic];
    uint64_t footer_pos = size - kFooterAndMagic;
    src->read(footer_pos, tail, sizeof tail);
    if (!std::equal(tail + 29, tail + 37, kMagic.begin())) {
      fail(size - 8, "no trailing magic: the file is incomplete (truncated by a crash? try recover)");
    }
    if (tail[0] != static_cast<uint8_t>(Opcode::Footer) || detail::load_le(tail + 1, 8) != kFooterContent) {
      fail(footer_pos, "no Footer record before the trailing magic");
    }
    Cursor fc(tail + 9, kFooterContent, "Footer of " + name());
    Summary s;
    s.footer = detail::decode_footer(fc);
    if (s.footer.summary_start == 0) fail(footer_pos, "the file has no summary section");
    if (s.footer.summary_start < header_end || s.footer.summary_start > footer_pos) {
      fail(footer_pos, "footer's summary_start " + std::to_string(s.footer.summary_start) + " lies outside the file");
    }
    if (s.footer.summary_offset_start != 0 &&
        (s.footer.summary_offset_start < s.footer.summary_start || s.footer.summary_offset_start > footer_pos)) {
      fail(footer_pos, "footer's summary_offset_start " + std::to_string(s.footer.summary_offset_start) +
                           " lies outside the summary");
    }
    std::vector<uint8_t> buf(footer_pos - s.footer.summary_start);
    src->read(s.footer.summary_start, buf.data(), buf.size());
    if (s.footer.summary_crc != 0) {
      uint32_t crc = crc32(buf.data(), buf.size());
      crc = crc32(tail, 9 + 16, crc);
      if (crc != s.footer.summary_crc) {
        fail(footer_pos, "summary CRC mismatch: computed " + std::to_string(crc) + ", footer says " +
                             std::to_string(s.footer.summary_crc));
      }
    }
    size_t pos = 0;
    while (pos < buf.size()) {
      uint64_t abs = s.footer.summary_start + pos;
      if (buf.size() - pos < kRecordPrefix) fail(abs, "truncated record in the summary");
      uint8_t op = buf[pos];
      uint64_t len = detail::load_le(&buf[pos + 1], 8);
      if (len > buf.size() - pos - kRecordPrefix) {
        fail(abs, "summary " + opcode_name(op) + " record declares " + std::to_string(len) + " bytes, only " +
                      std::to_string(buf.size() - pos - kRecordPrefix) + " remain");
      }
      Cursor c(&buf[pos + 9], len,
               opcode_name(op) + " record in the summary of " + name() + " at offset " + std::to_string(abs));
      switch (static_cast<Opcode>(op)) {
        case Opcode::Schema: {
          Schema sc = detail::decode_schema(c);
          if (sc.id != 0) s.schemas[sc.id] = std::move(sc);
          break;
        }
        case Opcode::Channel: {
          Channel ch = detail::decode_channel(c);
          s.channels[ch.id] = std::move(ch);
          break;
        }
        case Opcode::Statistics:
          s.statistics = detail::decode_statistics(c);
          break;
        case Opcode::ChunkIndex:
          s.chunk_indexes.push_back(detail::decode_chunk_index(c));
          break;
        case Opcode::MetadataIndex:
          s.metadata_indexes.push_back(detail::decode_metadata_index(c));
          break;
        case Opcode::SummaryOffset:
          s.summary_offsets.push_back(detail::decode_summary_offset(c));
          break;
        case Opcode::AttachmentIndex:
          s.attachment_indexes++;
          break;
        default:
          break;  // unknown or irrelevant records are skipped, as the spec asks
      }
      pos += kRecordPrefix + len;
    }
    summary = std::move(s);
  }

  /// Decompresses a chunk's records and checks its CRC.
  void unpack_chunk(const ChunkInfo& k, std::string_view records, std::vector<uint8_t>& out, uint64_t offset,
                    bool validate) const {
    std::string ctx = "Chunk " + at(name(), offset);
    if (k.uncompressed_size > detail::kMaxChunkBytes) {
      fail(offset, "chunk declares " + std::to_string(k.uncompressed_size) + " uncompressed bytes (limit " +
                       std::to_string(detail::kMaxChunkBytes) + ")");
    }
    decompress(k.compression, reinterpret_cast<const uint8_t*>(records.data()), records.size(), k.uncompressed_size,
               out, ctx);
    if (validate && k.uncompressed_crc != 0) {
      uint32_t crc = crc32(out.data(), out.size());
      if (crc != k.uncompressed_crc) {
        fail(offset, "chunk CRC mismatch: computed " + std::to_string(crc) + ", chunk says " +
                         std::to_string(k.uncompressed_crc));
      }
    }
  }
};

Reader::Reader(const std::string& path) : Reader(Source::file(path)) {}

Reader::Reader(std::unique_ptr<Source> source) : impl_(std::make_unique<Impl>()) {
  impl_->src = std::move(source);
  impl_->open();
}

Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

const Header& Reader::header() const { return impl_->header; }
uint64_t Reader::file_size() const { return impl_->src->size(); }
const std::string& Reader::name() const { return impl_->name(); }

const Summary& Reader::summary() {
  if (!impl_->summary) impl_->read_summary();
  return *impl_->summary;
}

bool Reader::has_summary() {
  try {
    summary();
    return true;
  } catch (const Error&) {
    return false;
  }
}

SequentialResult Reader::read_sequential(const RecordVisitor& v, const ReadOptions& o) {
  auto& d = *impl_;
  SequentialResult r;
  if (v.on_header) v.on_header(d.header);
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  uint64_t size = d.src->size();
  uint64_t pos = d.header_end;
  uint32_t data_crc = d.header_crc;
  uint32_t summary_crc = 0;
  uint64_t summary_start = 0;
  std::vector<uint8_t> rec, chunk;

  auto want = [&](const MessageView& m) {
    return m.log_time >= o.start_time && m.log_time <= o.end_time &&
           (o.channels.empty() || o.channels.count(m.channel_id));
  };
  auto add_schema = [&](const Schema& s, uint64_t off) {
    if (s.id == 0) return;  // invalid by the spec; readers ignore it
    auto [it, fresh] = schemas.emplace(s.id, s);
    if (!fresh && !(it->second == s)) d.fail(off, "schema id " + std::to_string(s.id) + " redefined differently");
    if (fresh && v.on_schema) v.on_schema(s);
  };
  auto add_channel = [&](const Channel& c, uint64_t off) {
    if (c.schema_id != 0 && !schemas.count(c.schema_id)) {
      d.fail(off, "channel " + std::to_string(c.id) + " '" + c.topic + "' refers to unknown schema id " +
                      std::to_string(c.schema_id));
    }
    auto [it, fresh] = channels.emplace(c.id, c);
    if (!fresh && !(it->second == c)) d.fail(off, "channel id " + std::to_string(c.id) + " redefined differently");
    if (fresh && v.on_channel) v.on_channel(c);
  };
  auto message = [&](const MessageView& m, uint64_t off) {
    auto it = channels.find(m.channel_id);
    if (it == channels.end()) d.fail(off, "message on unknown channel id " + std::to_string(m.channel_id));
    r.messages++;
    if (v.on_message && want(m)) v.on_message(it->second, m);
  };

  while (true) {
    auto [op, len] = d.prefix(pos, size, r.data_end_found ? "summary section" : "data section");
    if (op == static_cast<uint8_t>(Opcode::Footer)) {
      if (len != kFooterContent) d.fail(pos, "Footer record has length " + std::to_string(len) + ", not 20");
      uint8_t f[kFooterContent + kMagic.size()];
      if (size - pos - kRecordPrefix < sizeof f) d.fail(pos, "truncated after the Footer: no trailing magic");
      d.src->read(pos + kRecordPrefix, f, sizeof f);
      if (!std::equal(f + kFooterContent, f + sizeof f, kMagic.begin())) d.fail(pos + 29, "bad trailing magic");
      if (pos + kFooterAndMagic != size) {
        d.fail(pos + kFooterAndMagic, std::to_string(size - pos - kFooterAndMagic) + " bytes after the trailing magic");
      }
      Cursor fc(f, kFooterContent, "Footer of " + d.name());
      Footer footer = detail::decode_footer(fc);
      if (o.validate_crc && footer.summary_crc != 0 && summary_start != 0) {
        if (footer.summary_start != summary_start) {
          d.fail(pos, "footer's summary_start " + std::to_string(footer.summary_start) +
                          " is not where the summary "
                          "starts (" +
                          std::to_string(summary_start) + ")");
        }
        uint8_t pre[kRecordPrefix + 16];
        d.src->read(pos, pre, sizeof pre);
        uint32_t crc = crc32(pre, sizeof pre, summary_crc);
        if (crc != footer.summary_crc) {
          d.fail(pos, "summary CRC mismatch: computed " + std::to_string(crc) + ", footer says " +
                          std::to_string(footer.summary_crc));
        }
      }
      r.footer_found = true;
      break;
    }
    if (v.on_record) v.on_record(pos, op, len);
    const bool decoded = op == static_cast<uint8_t>(Opcode::Schema) || op == static_cast<uint8_t>(Opcode::Channel) ||
                         op == static_cast<uint8_t>(Opcode::Message) || op == static_cast<uint8_t>(Opcode::Chunk) ||
                         op == static_cast<uint8_t>(Opcode::Metadata) || op == static_cast<uint8_t>(Opcode::DataEnd) ||
                         op == static_cast<uint8_t>(Opcode::Header);
    if (!decoded) {
      // Records this reader does not need are only checksummed, in blocks: their size is bounded by the
      // file's, not by memory.
      uint8_t block[1 << 16];
      for (uint64_t done = 0; done < kRecordPrefix + len;) {
        size_t n = static_cast<size_t>(std::min<uint64_t>(sizeof block, kRecordPrefix + len - done));
        d.src->read(pos + done, block, n);
        if (r.data_end_found) {
          if (summary_start == 0) summary_start = pos;
          summary_crc = crc32(block, n, summary_crc);
        } else {
          data_crc = crc32(block, n, data_crc);
        }
        done += n;
      }
      pos += kRecordPrefix + len;
      continue;
    }
    if (len > detail::kMaxChunkBytes) {
      d.fail(pos, opcode_name(op) + " record of " + std::to_string(len) +
                      " bytes is larger than this reader accepts (" + std::to_string(detail::kMaxChunkBytes) + ")");
    }
    rec.resize(kRecordPrefix + len);
    d.src->read(pos, rec.data(), rec.size());
    const uint8_t* content = rec.data() + kRecordPrefix;
    std::string what = opcode_name(op) + " record " + at(d.name(), pos);
    Cursor c(content, len, what);
    bool is_data_end = op == static_cast<uint8_t>(Opcode::DataEnd);
    if (!r.data_end_found && !is_data_end) data_crc = crc32(rec.data(), rec.size(), data_crc);
    if (r.data_end_found) {
      if (summary_start == 0) summary_start = pos;
      summary_crc = crc32(rec.data(), rec.size(), summary_crc);
    }
    if (r.data_end_found) {
      // The summary repeats schemas and channels; they are checked for consistency, not reported again.
      if (op == static_cast<uint8_t>(Opcode::Schema)) add_schema(detail::decode_schema(c), pos);
      if (op == static_cast<uint8_t>(Opcode::Channel)) add_channel(detail::decode_channel(c), pos);
      pos += kRecordPrefix + len;
      continue;
    }
    switch (static_cast<Opcode>(op)) {
      case Opcode::Header:
        d.fail(pos, "a second Header record");
      case Opcode::DataEnd: {
        r.data_end_found = true;
        r.data_crc_computed = data_crc;
        r.data_crc_stored = detail::decode_data_end(c);
        if (o.validate_crc && r.data_crc_stored != 0 && r.data_crc_stored != data_crc) {
          d.fail(pos, "data section CRC mismatch: computed " + std::to_string(data_crc) + ", Data End says " +
                          std::to_string(r.data_crc_stored));
        }
        break;
      }
      case Opcode::Schema:
        add_schema(detail::decode_schema(c), pos);
        break;
      case Opcode::Channel:
        add_channel(detail::decode_channel(c), pos);
        break;
      case Opcode::Message:
        message(detail::decode_message(c), pos);
        break;
      case Opcode::Metadata: {
        Metadata m = detail::decode_metadata(c);
        if (v.on_metadata) v.on_metadata(m);
        break;
      }
      case Opcode::Chunk: {
        std::string_view records;
        ChunkInfo k = detail::decode_chunk(c, records);
        if (v.on_chunk) v.on_chunk(pos, k);
        r.chunks++;
        d.unpack_chunk(k, records, chunk, pos, o.validate_crc);
        size_t ip = 0;
        while (ip < chunk.size()) {
          if (chunk.size() - ip < kRecordPrefix)
            d.fail(pos, "truncated record inside the chunk at byte " + std::to_string(ip));
          uint8_t iop = chunk[ip];
          uint64_t ilen = detail::load_le(&chunk[ip + 1], 8);
          if (ilen > chunk.size() - ip - kRecordPrefix) {
            d.fail(pos, opcode_name(iop) + " record at byte " + std::to_string(ip) + " of the chunk declares " +
                            std::to_string(ilen) + " bytes, only " + std::to_string(chunk.size() - ip - kRecordPrefix) +
                            " remain");
          }
          Cursor ic(&chunk[ip + kRecordPrefix], ilen,
                    opcode_name(iop) + " record at byte " + std::to_string(ip) + " of the chunk " + at(d.name(), pos));
          switch (static_cast<Opcode>(iop)) {
            case Opcode::Schema:
              add_schema(detail::decode_schema(ic), pos);
              break;
            case Opcode::Channel:
              add_channel(detail::decode_channel(ic), pos);
              break;
            case Opcode::Message:
              message(detail::decode_message(ic), pos);
              break;
            default:
              break;
          }
          ip += kRecordPrefix + ilen;
        }
        break;
      }
      default:
        break;  // Message Index, Attachment, unknown opcodes: framing checked, content not needed here
    }
    pos += kRecordPrefix + len;
  }
  return r;
}

void Reader::read_indexed(const std::function<void(const Channel&, const MessageView&)>& on_message,
                          const ReadOptions& o) {
  auto& d = *impl_;
  const Summary& s = summary();
  uint64_t size = d.src->size();
  std::vector<const ChunkIndex*> chunks;
  for (const auto& ci : s.chunk_indexes) {
    if (ci.message_end_time < o.start_time || ci.message_start_time > o.end_time) continue;
    if (!o.channels.empty() && !ci.message_index_offsets.empty()) {
      bool any = false;
      for (uint16_t ch : o.channels) any = any || ci.message_index_offsets.count(ch);
      if (!any) continue;
    }
    chunks.push_back(&ci);
  }
  std::stable_sort(chunks.begin(), chunks.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
    return a->message_start_time < b->message_start_time;
  });

  struct Entry {
    uint64_t log_time;
    size_t chunk;
    uint64_t offset;
    bool operator>(const Entry& e) const {
      if (log_time != e.log_time) return log_time > e.log_time;
      if (chunk != e.chunk) return chunk > e.chunk;
      return offset > e.offset;
    }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  std::map<size_t, std::pair<std::vector<uint8_t>, size_t>> loaded;  // chunk -> (records, messages left)
  std::vector<uint8_t> rec;

  auto load = [&](size_t n) {
    const ChunkIndex& ci = *chunks[n];
    uint64_t off = ci.chunk_start_offset;
    if (off < d.header_end || off > size || ci.chunk_length > size - off) {
      d.fail(off, "chunk index points outside the file (length " + std::to_string(ci.chunk_length) + ")");
    }
    auto [op, len] = d.prefix(off, off + ci.chunk_length, "chunk");
    if (op != static_cast<uint8_t>(Opcode::Chunk))
      d.fail(off, "chunk index points at a " + opcode_name(op) + " record");
    rec.resize(len);
    d.src->read(off + kRecordPrefix, rec.data(), len);
    Cursor c(rec.data(), len, "Chunk record " + at(d.name(), off));
    std::string_view records;
    ChunkInfo k = detail::decode_chunk(c, records);
    auto& slot = loaded[n];
    d.unpack_chunk(k, records, slot.first, off, o.validate_crc);
    const auto& data = slot.first;
    auto add = [&](uint64_t t, uint64_t mo, uint16_t channel) {
      if (t < o.start_time || t > o.end_time) return;
      if (!o.channels.empty() && !o.channels.count(channel)) return;
      heap.push({t, n, mo});
      slot.second++;
    };
    if (!ci.message_index_offsets.empty()) {
      uint64_t ip = off + ci.chunk_length;
      if (ip > size || ci.message_index_length > size - ip) {
        d.fail(ip, "message indexes of the chunk at " + std::to_string(off) + " run past the end of the file");
      }
      std::vector<uint8_t> idx(ci.message_index_length);
      d.src->read(ip, idx.data(), idx.size());
      for (const auto& [channel, where] : ci.message_index_offsets) {
        if (!o.channels.empty() && !o.channels.count(channel)) continue;
        if (where < ip || where - ip >= idx.size()) d.fail(where, "message index offset outside the index records");
        size_t p = where - ip;
        if (idx.size() - p < kRecordPrefix || idx[p] != static_cast<uint8_t>(Opcode::MessageIndex)) {
          d.fail(where, "no Message Index record where the chunk index says");
        }
        uint64_t mlen = detail::load_le(&idx[p + 1], 8);
        if (mlen > idx.size() - p - kRecordPrefix) d.fail(where, "Message Index record runs past its chunk's indexes");
        Cursor mc(&idx[p + kRecordPrefix], mlen, "Message Index " + at(d.name(), where));
        MessageIndex mi = detail::decode_message_index(mc);
        if (mi.channel_id != channel) d.fail(where, "Message Index is for channel " + std::to_string(mi.channel_id));
        for (const auto& [t, mo] : mi.records) {
          if (mo >= data.size()) d.fail(where, "message index points past the chunk's end");
          add(t, mo, channel);
        }
      }
    } else {
      size_t p = 0;
      while (p < data.size()) {
        if (data.size() - p < kRecordPrefix) d.fail(off, "truncated record inside the chunk");
        uint64_t ilen = detail::load_le(&data[p + 1], 8);
        if (ilen > data.size() - p - kRecordPrefix) d.fail(off, "record inside the chunk runs past its end");
        if (data[p] == static_cast<uint8_t>(Opcode::Message) && ilen >= 22) {
          add(detail::load_le(&data[p + 9 + 6], 8), p, static_cast<uint16_t>(detail::load_le(&data[p + 9], 2)));
        }
        p += kRecordPrefix + ilen;
      }
    }
    if (slot.second == 0) loaded.erase(n);
  };

  size_t next = 0;
  while (true) {
    while (next < chunks.size() && (heap.empty() || chunks[next]->message_start_time <= heap.top().log_time)) {
      load(next++);
    }
    if (heap.empty()) break;
    Entry e = heap.top();
    heap.pop();
    auto& slot = loaded.at(e.chunk);
    const auto& data = slot.first;
    uint64_t coff = chunks[e.chunk]->chunk_start_offset;
    if (data.size() - e.offset < kRecordPrefix || data[e.offset] != static_cast<uint8_t>(Opcode::Message)) {
      d.fail(coff, "message index points at byte " + std::to_string(e.offset) + " of the chunk, not at a Message");
    }
    uint64_t mlen = detail::load_le(&data[e.offset + 1], 8);
    if (mlen > data.size() - e.offset - kRecordPrefix) d.fail(coff, "indexed Message runs past the chunk's end");
    Cursor mc(&data[e.offset + kRecordPrefix], mlen, "Message in the chunk " + at(d.name(), coff));
    MessageView m = detail::decode_message(mc);
    auto ch = s.channels.find(m.channel_id);
    if (ch == s.channels.end())
      d.fail(coff, "message on channel " + std::to_string(m.channel_id) + ", not in the summary");
    on_message(ch->second, m);
    if (--slot.second == 0) loaded.erase(e.chunk);
  }
}

}  // namespace tactile::mcap
