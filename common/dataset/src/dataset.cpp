#include "tactile/dataset/dataset.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <thread>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"

static_assert(std::endian::native == std::endian::little, "the dataset format is little-endian");

namespace tactile::dataset {
namespace {

constexpr char kMagic[8] = {'T', 'A', 'C', 'T', 'D', 'S', 'E', 'T'};
constexpr char kChunkMagic[4] = {'T', 'D', 'C', 'K'};
constexpr char kFooterMagic[4] = {'T', 'D', 'F', 'T'};
constexpr char kEndMagic[4] = {'T', 'D', 'E', 'N'};
constexpr size_t kChunkHeaderBytes = 4 + 4 + 8 + 8 + 4 + 4;  // magic n raw comp crc_comp crc_header
constexpr size_t kTrailerBytes = 8 + 4;                      // footer offset + end magic
constexpr size_t kSampleHeaderBytes = 1 + 1 + 2 + 4 + 2 + 2 + 4 + 8 + 16;
// A sanity bound so a corrupt size never makes us allocate gigabytes: 4096 frames of 256 x 256.
constexpr uint64_t kMaxChunkRaw = uint64_t{1} << 34;

uint32_t crc(const void* p, size_t n, uint32_t start = 0) {
  uLong c = start;
  const auto* b = static_cast<const Bytef*>(p);
  while (n > 0) {  // zlib's crc32 takes a uInt length
    const auto step = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    c = crc32(c, b, step);
    b += step;
    n -= step;
  }
  return static_cast<uint32_t>(c);
}

template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

// Bounds-checked little-endian cursor over a byte range; every failure names the origin and offset.
class Cursor {
 public:
  Cursor(const char* data, size_t size, std::string origin, uint64_t base)
      : p_(data), size_(size), origin_(std::move(origin)), base_(base) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  const char* take(size_t n, const char* what) {
    need(n, what);
    const char* r = p_ + pos_;
    pos_ += n;
    return r;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return size_ - pos_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw InvalidInput(origin_ + ": " + why + " at byte " + std::to_string(base_ + pos_));
  }

 private:
  void need(size_t n, const char* what) const {
    if (size_ - pos_ < n) {
      throw InvalidInput(origin_ + ": truncated while reading " + what + " at byte " + std::to_string(base_ + pos_) +
                         " (needs " + std::to_string(n) + " bytes, " + std::to_string(size_ - pos_) + " left)");
    }
  }
  const char* p_;
  size_t size_;
  size_t pos_ = 0;
  std::string origin_;
  uint64_t base_;
};

std::string encode_header(const Metadata& md) {
  std::string body;
  put<uint32_t>(body, kFormatVersion);
  put<uint32_t>(body, static_cast<uint32_t>(md.size()));
  for (const auto& [k, v] : md) {
    if (k.size() > 65535) throw InvalidInput("dataset metadata key longer than 65535 bytes: '" + k.substr(0, 40) + "...'");
    if (k.find_first_of(std::string("\n\0", 2)) != std::string::npos ||
        v.find_first_of(std::string("\n\0", 2)) != std::string::npos)
      throw InvalidInput("dataset metadata '" + k + "' contains a newline or NUL");
    put<uint16_t>(body, static_cast<uint16_t>(k.size()));
    body += k;
    put<uint32_t>(body, static_cast<uint32_t>(v.size()));
    body += v;
  }
  std::string out(kMagic, sizeof(kMagic));
  put<uint32_t>(out, static_cast<uint32_t>(body.size()));
  out += body;
  put<uint32_t>(out, crc(body.data(), body.size()));
  return out;
}

void validate(const Sample& s) {
  if (s.frames.empty()) throw InvalidInput("dataset sample (object '" + s.object + "') has no frames");
  if (!is_event_id(static_cast<int>(s.label)))
    throw InvalidInput("dataset sample (object '" + s.object + "') has label id " +
                       std::to_string(static_cast<int>(s.label)) + ", not 0..6");
  if (static_cast<int>(s.split) > 2)
    throw InvalidInput("dataset sample (object '" + s.object + "') has split id " +
                       std::to_string(static_cast<int>(s.split)));
  if (s.object.size() > 65535) throw InvalidInput("dataset sample object name longer than 65535 bytes");
  if (!(s.rate_hz > 0.f) || !std::isfinite(s.rate_hz))
    throw InvalidInput("dataset sample (object '" + s.object + "') has rate " + std::to_string(s.rate_hz) + " Hz");
  const Field& f0 = s.frames.front();
  if (f0.rows <= 0 || f0.cols <= 0 || f0.rows > 65535 || f0.cols > 65535)
    throw InvalidInput("dataset sample (object '" + s.object + "') has a " + std::to_string(f0.rows) + "x" +
                       std::to_string(f0.cols) + " field");
  for (size_t i = 0; i < s.frames.size(); ++i) {
    const Field& f = s.frames[i];
    if (f.rows != f0.rows || f.cols != f0.cols || f.dx.size() != f.size() || f.dy.size() != f.size())
      throw InvalidInput("dataset sample (object '" + s.object + "') frame " + std::to_string(i) + " is " +
                         std::to_string(f.rows) + "x" + std::to_string(f.cols) + " with " +
                         std::to_string(f.dx.size()) + "/" + std::to_string(f.dy.size()) + " values, frame 0 is " +
                         std::to_string(f0.rows) + "x" + std::to_string(f0.cols));
    for (size_t k = 0; k < f.size(); ++k) {
      if (!std::isfinite(f.dx[k]) || !std::isfinite(f.dy[k]))
        throw InvalidInput("dataset sample (object '" + s.object + "') frame " + std::to_string(i) +
                           " has a non-finite value at cell " + std::to_string(k));
    }
  }
}

// Floats are stored byte-plane shuffled (all first bytes, then all second bytes, ...): zstd compresses the
// slowly varying exponent bytes far better that way.
void append_sample(std::string& out, const Sample& s) {
  const Field& f0 = s.frames.front();
  put<uint8_t>(out, static_cast<uint8_t>(s.label));
  put<uint8_t>(out, static_cast<uint8_t>(s.split));
  put<uint16_t>(out, static_cast<uint16_t>(s.object.size()));
  put<uint32_t>(out, static_cast<uint32_t>(s.frames.size()));
  put<uint16_t>(out, static_cast<uint16_t>(f0.rows));
  put<uint16_t>(out, static_cast<uint16_t>(f0.cols));
  put<float>(out, s.rate_hz);
  put<uint64_t>(out, s.seed);
  put<float>(out, f0.bounds.x_min);
  put<float>(out, f0.bounds.x_max);
  put<float>(out, f0.bounds.y_min);
  put<float>(out, f0.bounds.y_max);
  out += s.object;
  const size_t per = f0.size();
  const size_t n = s.frames.size() * 2 * per;
  const size_t base = out.size();
  out.resize(base + n * 4);
  char* dst = out.data() + base;
  size_t i = 0;
  for (const Field& f : s.frames) {
    for (const auto* v : {&f.dx, &f.dy}) {
      for (size_t k = 0; k < per; ++k, ++i) {
        uint32_t u;
        std::memcpy(&u, &(*v)[k], 4);
        dst[i] = static_cast<char>(u & 0xff);
        dst[n + i] = static_cast<char>((u >> 8) & 0xff);
        dst[2 * n + i] = static_cast<char>((u >> 16) & 0xff);
        dst[3 * n + i] = static_cast<char>((u >> 24) & 0xff);
      }
    }
  }
}

Sample parse_sample(Cursor& c) {
  Sample s;
  const auto label = c.get<uint8_t>("sample label");
  if (!is_event_id(label)) c.fail("sample label id " + std::to_string(label) + " is not 0..6");
  s.label = static_cast<EventClass>(label);
  const auto split = c.get<uint8_t>("sample split");
  if (split > 2) c.fail("sample split id " + std::to_string(split) + " is not 0..2");
  s.split = static_cast<Split>(split);
  const auto name_len = c.get<uint16_t>("object name length");
  const auto frames = c.get<uint32_t>("frame count");
  const auto rows = c.get<uint16_t>("rows");
  const auto cols = c.get<uint16_t>("cols");
  s.rate_hz = c.get<float>("rate");
  s.seed = c.get<uint64_t>("seed");
  GridBounds b;
  b.x_min = c.get<float>("bounds");
  b.x_max = c.get<float>("bounds");
  b.y_min = c.get<float>("bounds");
  b.y_max = c.get<float>("bounds");
  s.object.assign(c.take(name_len, "object name"), name_len);
  if (frames == 0 || rows == 0 || cols == 0)
    c.fail("sample with " + std::to_string(frames) + " frames of " + std::to_string(rows) + "x" + std::to_string(cols));
  const size_t per = static_cast<size_t>(rows) * cols;
  const size_t n = static_cast<size_t>(frames) * 2 * per;
  if (c.left() / 4 < n) c.fail("sample data truncated (" + std::to_string(n * 4) + " bytes expected)");
  const auto* src = reinterpret_cast<const unsigned char*>(c.take(n * 4, "field values"));
  s.frames.reserve(frames);
  size_t i = 0;
  for (uint32_t fi = 0; fi < frames; ++fi) {
    Field f(rows, cols);
    f.bounds = b;
    for (auto* v : {&f.dx, &f.dy}) {
      for (size_t k = 0; k < per; ++k, ++i) {
        const uint32_t u = uint32_t{src[i]} | (uint32_t{src[n + i]} << 8) | (uint32_t{src[2 * n + i]} << 16) |
                           (uint32_t{src[3 * n + i]} << 24);
        std::memcpy(&(*v)[k], &u, 4);
      }
    }
    s.frames.push_back(std::move(f));
  }
  return s;
}

class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path) : path_(path.string()) {
    fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw IoError("cannot open dataset '" + path_ + "': " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      ::close(fd_);
      throw IoError("cannot stat dataset '" + path_ + "': " + std::strerror(errno));
    }
    size_ = static_cast<size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
      if (p == MAP_FAILED) {
        ::close(fd_);
        throw IoError("cannot map dataset '" + path_ + "': " + std::strerror(errno));
      }
      data_ = static_cast<const char*>(p);
      ::madvise(p, size_, MADV_SEQUENTIAL);
    }
  }
  ~MappedFile() {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const char* data() const { return data_; }
  size_t size() const { return size_; }
  const std::string& name() const { return path_; }
  /// Drops the pages of [offset, offset + len) from the process (they stay in the page cache): a reader done
  /// with a chunk keeps its resident memory at about one chunk.
  void release(uint64_t offset, uint64_t len) const {
    if (data_ == nullptr || offset >= size_) return;
    const uint64_t page = static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
    const uint64_t begin = offset / page * page, end = std::min<uint64_t>(size_, offset + len);
    if (end > begin) ::madvise(const_cast<char*>(data_) + begin, end - begin, MADV_DONTNEED);
  }

 private:
  std::string path_;
  int fd_ = -1;
  const char* data_ = nullptr;
  size_t size_ = 0;
};

struct ChunkRef {
  uint64_t offset = 0;  // of the chunk header
  uint32_t samples = 0;
  uint64_t raw = 0;
  uint64_t comp = 0;
  uint32_t crc_comp = 0;
};

struct Layout {
  uint32_t version = 0;
  Metadata metadata;
  size_t header_end = 0;
  std::vector<ChunkRef> chunks;  // as scanned
  bool has_footer = false;
  uint64_t footer_samples = 0;
  std::string truncation;  // why the scan stopped early, if it did
};

Layout parse_header(const MappedFile& f) {
  Layout L;
  Cursor c(f.data(), f.size(), "dataset '" + f.name() + "'", 0);
  if (f.size() < sizeof(kMagic) || std::memcmp(f.data(), kMagic, sizeof(kMagic)) != 0)
    throw InvalidInput("dataset '" + f.name() + "': not a tactile dataset (magic 'TACTDSET' missing at byte 0)");
  c.take(sizeof(kMagic), "magic");
  const auto body_len = c.get<uint32_t>("header length");
  const char* body = c.take(body_len, "header");
  const auto want = c.get<uint32_t>("header checksum");
  if (crc(body, body_len) != want) c.fail("header checksum mismatch");
  Cursor h(body, body_len, "dataset '" + f.name() + "' header", 12);
  L.version = h.get<uint32_t>("version");
  if (L.version != kFormatVersion)
    h.fail("format version " + std::to_string(L.version) + " is not supported (this reader knows version " +
           std::to_string(kFormatVersion) + ")");
  const auto n = h.get<uint32_t>("metadata count");
  for (uint32_t i = 0; i < n; ++i) {
    const auto kl = h.get<uint16_t>("metadata key length");
    std::string k(h.take(kl, "metadata key"), kl);
    const auto vl = h.get<uint32_t>("metadata value length");
    std::string v(h.take(vl, "metadata value"), vl);
    L.metadata.emplace(std::move(k), std::move(v));
  }
  L.header_end = c.pos();
  return L;
}

// Walks the chunk headers from the end of the file header; stops at the footer magic or at damage.
void scan_chunks(const MappedFile& f, Layout& L) {
  size_t pos = L.header_end;
  const std::string origin = "dataset '" + f.name() + "'";
  while (true) {
    if (f.size() - pos < 4) {
      L.truncation = "file ends at byte " + std::to_string(f.size()) + " without a footer";
      return;
    }
    if (std::memcmp(f.data() + pos, kFooterMagic, 4) == 0) break;
    if (std::memcmp(f.data() + pos, kChunkMagic, 4) != 0)
      throw InvalidInput(origin + ": corrupt: neither a chunk nor the footer at byte " + std::to_string(pos));
    if (f.size() - pos < kChunkHeaderBytes) {
      L.truncation = "chunk header at byte " + std::to_string(pos) + " is cut off";
      return;
    }
    Cursor c(f.data() + pos, kChunkHeaderBytes, origin, pos);
    c.take(4, "chunk magic");
    ChunkRef r;
    r.offset = pos;
    r.samples = c.get<uint32_t>("chunk sample count");
    r.raw = c.get<uint64_t>("chunk raw size");
    r.comp = c.get<uint64_t>("chunk compressed size");
    r.crc_comp = c.get<uint32_t>("chunk checksum");
    const auto crc_header = c.get<uint32_t>("chunk header checksum");
    if (crc(f.data() + pos, kChunkHeaderBytes - 4) != crc_header)
      throw InvalidInput(origin + ": corrupt chunk header (checksum mismatch) at byte " + std::to_string(pos));
    if (r.raw > kMaxChunkRaw)
      throw InvalidInput(origin + ": chunk at byte " + std::to_string(pos) + " claims " + std::to_string(r.raw) +
                         " bytes");
    if (f.size() - pos - kChunkHeaderBytes < r.comp) {
      L.truncation = "chunk at byte " + std::to_string(pos) + " needs " + std::to_string(r.comp) +
                     " bytes of data, the file has " + std::to_string(f.size() - pos - kChunkHeaderBytes);
      return;
    }
    L.chunks.push_back(r);
    pos += kChunkHeaderBytes + r.comp;
  }
  // Footer: magic, samples, chunks, entries, crc, then the trailer (footer offset + end magic).
  Cursor c(f.data() + pos, f.size() - pos, origin, pos);
  try {
    c.take(4, "footer magic");
    L.footer_samples = c.get<uint64_t>("footer sample count");
    const auto nchunks = c.get<uint64_t>("footer chunk count");
    if (nchunks != L.chunks.size())
      c.fail("footer lists " + std::to_string(nchunks) + " chunks, the file holds " + std::to_string(L.chunks.size()));
    uint64_t total = 0;
    for (uint64_t i = 0; i < nchunks; ++i) {
      const auto off = c.get<uint64_t>("footer chunk offset");
      const auto ns = c.get<uint32_t>("footer chunk samples");
      if (off != L.chunks[i].offset || ns != L.chunks[i].samples)
        c.fail("footer entry " + std::to_string(i) + " does not match chunk at byte " +
               std::to_string(L.chunks[i].offset));
      total += ns;
    }
    const size_t body_len = c.pos();
    const auto want = c.get<uint32_t>("footer checksum");
    if (crc(f.data() + pos, body_len) != want) c.fail("footer checksum mismatch");
    const auto footer_off = c.get<uint64_t>("footer offset");
    const char* end = c.take(4, "end magic");
    if (footer_off != pos || std::memcmp(end, kEndMagic, 4) != 0) c.fail("bad trailer");
    if (c.left() != 0) c.fail(std::to_string(c.left()) + " unexpected bytes after the trailer");
    if (total != L.footer_samples)
      c.fail("footer counts " + std::to_string(L.footer_samples) + " samples, its chunks hold " + std::to_string(total));
    L.has_footer = true;
  } catch (const InvalidInput& e) {
    if (std::string(e.what()).find("truncated") == std::string::npos) throw;
    L.truncation = std::string("footer is cut off (") + e.what() + ")";
  }
}

std::vector<Sample> decode_chunk(const MappedFile& f, const ChunkRef& r) {
  const std::string origin = "dataset '" + f.name() + "'";
  const char* comp = f.data() + r.offset + kChunkHeaderBytes;
  if (crc(comp, r.comp) != r.crc_comp)
    throw InvalidInput(origin + ": corrupt chunk (data checksum mismatch) at byte " + std::to_string(r.offset));
  std::string raw(r.raw, '\0');
  const size_t got = ZSTD_decompress(raw.data(), raw.size(), comp, r.comp);
  if (ZSTD_isError(got) || got != r.raw)
    throw InvalidInput(origin + ": chunk at byte " + std::to_string(r.offset) + " does not decompress (" +
                       (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "size mismatch") + ")");
  Cursor c(raw.data(), raw.size(), origin + " chunk at byte " + std::to_string(r.offset), 0);
  std::vector<Sample> out;
  out.reserve(r.samples);
  for (uint32_t i = 0; i < r.samples; ++i) out.push_back(parse_sample(c));
  if (c.left() != 0) c.fail(std::to_string(c.left()) + " unexpected bytes after the last sample");
  return out;
}

}  // namespace

std::string_view split_name(Split s) {
  switch (s) {
    case Split::Train: return "train";
    case Split::Validation: return "validation";
    case Split::HeldOut: return "held_out";
  }
  return "unknown";
}

std::optional<Split> split_from_name(std::string_view n) {
  if (n == "train") return Split::Train;
  if (n == "validation" || n == "val") return Split::Validation;
  if (n == "held_out" || n == "heldout" || n == "held-out") return Split::HeldOut;
  return std::nullopt;
}

std::vector<const Sample*> Dataset::of_split(Split s) const {
  std::vector<const Sample*> r;
  for (const auto& x : samples)
    if (x.split == s) r.push_back(&x);
  return r;
}

struct Writer::Impl {
  std::FILE* file = nullptr;
  std::filesystem::path partial;
  WriterOptions options;
  std::string buffer;
  uint32_t buffered = 0;
  uint64_t offset = 0;
  std::vector<std::pair<uint64_t, uint32_t>> index;
  ZSTD_CCtx* cctx = nullptr;
  bool closed = false;

  void write(const void* p, size_t n) {
    if (std::fwrite(p, 1, n, file) != n)
      throw IoError("cannot write dataset '" + partial.string() + "': " + std::strerror(errno));
    offset += n;
  }
};

Writer::Writer(std::filesystem::path path, Metadata metadata, WriterOptions options)
    : impl_(std::make_unique<Impl>()), path_(std::move(path)) {
  if (options.samples_per_chunk < 1)
    throw InvalidInput("dataset writer: samples_per_chunk " + std::to_string(options.samples_per_chunk) + " < 1");
  if (options.zstd_level < 1 || options.zstd_level > 19)
    throw InvalidInput("dataset writer: zstd level " + std::to_string(options.zstd_level) + " not in 1..19");
  const std::string header = encode_header(metadata);
  impl_->options = options;
  impl_->partial = path_;
  impl_->partial += ".partial";
  impl_->file = std::fopen(impl_->partial.c_str(), "wb");
  if (impl_->file == nullptr)
    throw IoError("cannot create dataset '" + impl_->partial.string() + "': " + std::strerror(errno));
  impl_->cctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(impl_->cctx, ZSTD_c_compressionLevel, options.zstd_level);
  impl_->write(header.data(), header.size());
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception& e) {
    spdlog::error("dataset writer: {}", e.what());
  }
  if (impl_->file != nullptr) std::fclose(impl_->file);
  if (impl_->cctx != nullptr) ZSTD_freeCCtx(impl_->cctx);
}

void Writer::add(const Sample& sample) {
  if (impl_->closed) throw InvalidInput("dataset writer '" + path_.string() + "': add() after close()");
  validate(sample);
  append_sample(impl_->buffer, sample);
  ++impl_->buffered;
  ++count_;
  if (impl_->buffered >= static_cast<uint32_t>(impl_->options.samples_per_chunk)) flush();
}

void Writer::flush() {
  Impl& I = *impl_;
  if (I.buffered == 0 || I.closed) return;
  std::string comp(ZSTD_compressBound(I.buffer.size()), '\0');
  const size_t n = ZSTD_compress2(I.cctx, comp.data(), comp.size(), I.buffer.data(), I.buffer.size());
  if (ZSTD_isError(n)) throw IoError(std::string("dataset writer: zstd failed: ") + ZSTD_getErrorName(n));
  std::string h(kChunkMagic, 4);
  put<uint32_t>(h, I.buffered);
  put<uint64_t>(h, I.buffer.size());
  put<uint64_t>(h, n);
  put<uint32_t>(h, crc(comp.data(), n));
  put<uint32_t>(h, crc(h.data(), h.size()));
  I.index.emplace_back(I.offset, I.buffered);
  I.write(h.data(), h.size());
  I.write(comp.data(), n);
  if (std::fflush(I.file) != 0)
    throw IoError("cannot write dataset '" + I.partial.string() + "': " + std::strerror(errno));
  I.buffer.clear();
  I.buffered = 0;
}

void Writer::close() {
  Impl& I = *impl_;
  if (I.closed) return;
  flush();
  I.closed = true;
  const uint64_t footer_off = I.offset;
  std::string ft(kFooterMagic, 4);
  put<uint64_t>(ft, count_);
  put<uint64_t>(ft, I.index.size());
  for (const auto& [off, n] : I.index) {
    put<uint64_t>(ft, off);
    put<uint32_t>(ft, n);
  }
  put<uint32_t>(ft, crc(ft.data(), ft.size()));
  put<uint64_t>(ft, footer_off);
  ft.append(kEndMagic, 4);
  I.write(ft.data(), ft.size());
  if (std::fflush(I.file) != 0 || ::fsync(::fileno(I.file)) != 0)
    throw IoError("cannot write dataset '" + I.partial.string() + "': " + std::strerror(errno));
  std::fclose(I.file);
  I.file = nullptr;
  std::error_code ec;
  std::filesystem::rename(I.partial, path_, ec);
  if (ec) throw IoError("cannot rename '" + I.partial.string() + "' to '" + path_.string() + "': " + ec.message());
}

void write_dataset(const std::filesystem::path& path, const Dataset& dataset, WriterOptions options) {
  Writer w(path, dataset.metadata, options);
  for (const auto& s : dataset.samples) w.add(s);
  w.close();
}

namespace {
// The header and chunk index of a file to read; a truncated file is an error unless allowed.
Layout readable_layout(const MappedFile& f, const ReadOptions& options) {
  Layout L = parse_header(f);
  scan_chunks(f, L);
  if (!L.has_footer && !options.allow_truncated)
    throw InvalidInput("dataset '" + f.name() + "': truncated or unfinished (" + L.truncation + "; " +
                       std::to_string(L.chunks.size()) +
                       " complete chunks before it; ReadOptions::allow_truncated recovers them)");
  return L;
}
}  // namespace

Metadata for_each_sample(const std::filesystem::path& path, const std::function<void(Sample&)>& visit,
                         ReadOptions options) {
  MappedFile f(path);
  Layout L = readable_layout(f, options);
  for (const auto& chunk : L.chunks) {
    auto samples = decode_chunk(f, chunk);
    f.release(chunk.offset, kChunkHeaderBytes + chunk.comp);
    for (auto& s : samples) visit(s);
  }
  return std::move(L.metadata);
}

Dataset read_dataset(const std::filesystem::path& path, ReadOptions options) {
  MappedFile f(path);
  Layout L = readable_layout(f, options);
  std::vector<std::vector<Sample>> parts(L.chunks.size());
  int threads = options.threads > 0 ? options.threads
                                    : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 2u));
  threads = std::max(1, std::min<int>(threads, static_cast<int>(L.chunks.size())));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto work = [&](int t) {
    try {
      for (size_t i = static_cast<size_t>(t); i < L.chunks.size(); i += static_cast<size_t>(threads))
        parts[i] = decode_chunk(f, L.chunks[i]);
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  Dataset d;
  d.metadata = std::move(L.metadata);
  size_t total = 0;
  for (const auto& p : parts) total += p.size();
  d.samples.reserve(total);
  for (auto& p : parts)
    for (auto& s : p) d.samples.push_back(std::move(s));
  return d;
}

bool is_dataset_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[sizeof(kMagic)] = {};
  f.read(magic, sizeof magic);
  return f.gcount() == static_cast<std::streamsize>(sizeof magic) && std::memcmp(magic, kMagic, sizeof magic) == 0;
}

Summary read_summary(const std::filesystem::path& path) {
  MappedFile f(path);
  Layout L = parse_header(f);
  scan_chunks(f, L);
  if (!L.has_footer) throw InvalidInput("dataset '" + f.name() + "': truncated or unfinished (" + L.truncation + ")");
  Summary s;
  s.version = L.version;
  s.metadata = L.metadata;
  s.samples = L.footer_samples;
  s.chunks = L.chunks.size();
  s.file_bytes = f.size();
  return s;
}

std::vector<Field> resample(std::span<const Field> frames, int stride) {
  if (stride < 1) throw InvalidInput("resample: stride " + std::to_string(stride) + " < 1");
  std::vector<Field> out;
  const auto n = static_cast<ptrdiff_t>(frames.size());
  for (ptrdiff_t i = (n - 1) % stride; i < n; i += stride) out.push_back(frames[static_cast<size_t>(i)]);
  return out;
}

void assign_validation_split(std::vector<Sample>& samples, uint64_t seed, double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0))
    throw InvalidInput("assign_validation_split: fraction " + std::to_string(fraction) + " not in [0, 1]");
  for (int c = 0; c < kNumEventClasses; ++c) {
    std::vector<size_t> idx;
    for (size_t i = 0; i < samples.size(); ++i)
      if (samples[i].split != Split::HeldOut && static_cast<int>(samples[i].label) == c) idx.push_back(i);
    // Our own Fisher-Yates over a fixed engine: std::shuffle's algorithm differs between standard libraries.
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(c));
    for (size_t i = idx.size(); i > 1; --i) std::swap(idx[i - 1], idx[rng() % i]);
    const auto nval = static_cast<size_t>(std::llround(fraction * static_cast<double>(idx.size())));
    for (size_t k = 0; k < idx.size(); ++k) samples[idx[k]].split = k < nval ? Split::Validation : Split::Train;
  }
}

}  // namespace tactile::dataset
