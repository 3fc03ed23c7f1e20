#pragma once
// Writing MCAP files: chunked, compressed in a background thread, indexed, with a summary, and safe
// against a crash (SIGKILL) mid-recording: chunks are closed when full or at least every
// chunk_max_duration, and each one is handed to the kernel (or the disk) as soon as it is written, so
// a killed recorder loses only the chunk it was filling. `recover()` (recover.hpp) turns such a file
// back into a complete one.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tactile/mcap/records.hpp"

namespace tactile::mcap {

/// How far each chunk is pushed once it is compressed. The writer never keeps a finished chunk in a
/// user-space buffer: it goes to the file with write(2) at once.
enum class SyncMode {
  Kernel,  ///< write(2) only: in the page cache, survives the process being killed (default)
  Disk,    ///< write(2) + fdatasync(2): on the disk, survives power loss (slower)
};

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "tactile-mcap 0.1";
  Compression compression = Compression::Zstd;
  /// zstd level (1 = fastest of the normal levels; negative levels are faster still); for lz4 0 is the
  /// fast mode and > 0 an HC level.
  int compression_level = 1;
  /// A chunk is closed once its uncompressed records reach this many bytes.
  uint64_t chunk_size = 1 << 20;
  /// ... or once it has been open this long (monotonic clock), even if no message arrives (the background
  /// thread checks; with background = false only write() does). 0 disables.
  int64_t chunk_max_duration_ns = 1'000'000'000;
  SyncMode sync = SyncMode::Kernel;
  /// Compress and write in a background thread (true), or in the calling thread (false).
  bool background = true;
  /// Chunks waiting for the background thread before write() blocks (back-pressure, never loss).
  size_t max_pending_chunks = 16;
};

/// Running totals of a Writer.
struct WriterStats {
  uint64_t messages = 0;
  uint64_t message_bytes = 0;       ///< payload bytes given to write()
  uint64_t chunks = 0;              ///< chunks written to the file so far
  uint64_t uncompressed_bytes = 0;  ///< chunk records before compression, of chunks written
  uint64_t compressed_bytes = 0;    ///< chunk records after compression, of chunks written
  uint64_t file_bytes = 0;          ///< bytes written to the file so far
  int64_t compress_ns = 0;          ///< time spent compressing (background thread)
  int64_t write_ns = 0;             ///< time spent in write(2)/fdatasync(2)
  int64_t blocked_ns = 0;           ///< time write() waited for a full queue
  size_t max_queue = 0;             ///< most chunks ever waiting
};

/// One MCAP file. Thread-safe: write() may be called from several threads at once.
class Writer {
 public:
  /// Creates (truncates) path and writes magic and header. Throws IoError if it cannot.
  explicit Writer(const std::string& path, WriterOptions options = {});
  /// Calls close(); errors are logged, never thrown.
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Registers a schema. schema.id 0 picks the next free id; an identical schema already registered
  /// returns its id. A given id that is taken by a different schema throws InvalidInput.
  uint16_t add_schema(Schema schema);
  uint16_t add_schema(std::string name, std::string encoding, std::string data);
  /// Registers a channel (same id rules); its schema_id must be 0 or registered.
  uint16_t add_channel(Channel channel);
  uint16_t add_channel(uint16_t schema_id, std::string topic, std::string message_encoding, KeyValues metadata = {});

  /// Appends one message. sequence: the publisher's counter if known, otherwise a per-channel count
  /// starting at 1. Throws InvalidInput for an unknown channel, IoError after a write failure.
  void write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const void* data, size_t size,
             std::optional<uint32_t> sequence = std::nullopt);
  /// A Metadata record (outside chunks; the open chunk is closed first to keep the order).
  void write_metadata(const Metadata& metadata);

  /// Closes the open chunk and waits until every chunk is written and synced as options say.
  void flush();
  /// flush(), then Data End, the summary (schemas, channels, statistics, chunk and metadata indexes),
  /// summary offsets, footer and magic. Idempotent. Throws IoError on a write failure.
  void close();

  WriterStats stats() const;
  Statistics statistics() const;
  const std::string& path() const;
  const WriterOptions& options() const;
  /// Registered schemas and channels, by id.
  std::vector<Schema> schemas() const;
  std::vector<Channel> channels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// When a RollingWriter starts the next file.
struct SplitOptions {
  uint64_t max_bytes = 0;       ///< file size (compressed, as written) before a new file; 0 = never
  int64_t max_duration_ns = 0;  ///< log-time span per file; 0 = never
};

/// A recording split over several files the way `ros2 bag record` splits a bag: without splitting the
/// file is `path` itself; with splitting, `path` "run.mcap" becomes run_0.mcap, run_1.mcap, ...
/// Every file is complete on its own: it repeats every schema and channel, with the same ids.
class RollingWriter {
 public:
  RollingWriter(std::string path, WriterOptions options = {}, SplitOptions split = {});
  ~RollingWriter();
  RollingWriter(const RollingWriter&) = delete;
  RollingWriter& operator=(const RollingWriter&) = delete;

  uint16_t add_schema(Schema schema);
  uint16_t add_channel(Channel channel);
  void write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const void* data, size_t size,
             std::optional<uint32_t> sequence = std::nullopt);
  void flush();
  void close();
  /// Files started so far, in order.
  std::vector<std::string> files() const;
  /// Totals over every file.
  WriterStats stats() const;
  /// The name of file number index for a base path: "run.mcap", 2 -> "run_2.mcap".
  static std::string split_name(const std::string& path, size_t index);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactile::mcap
