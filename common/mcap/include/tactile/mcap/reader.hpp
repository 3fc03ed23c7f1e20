#pragma once
// Reading MCAP files: sequentially (every record in file order, chunk and data-section CRCs checked) or
// through the summary and indexes (messages in log-time order, by time range and channel). Any
// truncated or corrupt input raises InvalidInput naming the file, the byte offset and what was wrong;
// the reader never reads out of bounds, never allocates more than the file can justify, never loops.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tactile/mcap/records.hpp"

namespace tactile::mcap {

/// Random-access bytes: a file (pread) or a buffer in memory.
class Source {
 public:
  virtual ~Source() = default;
  virtual uint64_t size() const = 0;
  /// Reads exactly n bytes at offset; throws IoError if they are not there.
  virtual void read(uint64_t offset, void* dst, size_t n) const = 0;
  /// Where the bytes come from, for error messages.
  virtual const std::string& name() const = 0;
  /// Opens a file (throws IoError naming it if it cannot).
  static std::unique_ptr<Source> file(const std::string& path);
  /// Wraps a copy of bytes; name is used in messages.
  static std::unique_ptr<Source> memory(std::string bytes, std::string name = "<memory>");
};

/// The summary section, read through the footer.
struct Summary {
  Footer footer;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<SummaryOffset> summary_offsets;
  uint64_t attachment_indexes = 0;  ///< counted, not kept
};

struct ReadOptions {
  uint64_t start_time = 0;                                   ///< log_time >= start_time
  uint64_t end_time = std::numeric_limits<uint64_t>::max();  ///< log_time <= end_time
  /// Only these channel ids (empty: all).
  std::set<uint16_t> channels;
  /// Check chunk CRCs (and, sequentially, the data section CRC and the summary CRC).
  bool validate_crc = true;
};

/// Callbacks of a sequential read; any may be empty.
struct RecordVisitor {
  std::function<void(const Header&)> on_header;
  std::function<void(const Schema&)> on_schema;
  std::function<void(const Channel&)> on_channel;
  /// Messages in file order; the view's data is valid during the call only.
  std::function<void(const Channel&, const MessageView&)> on_message;
  std::function<void(const Metadata&)> on_metadata;
  /// Every top-level record (offset of its opcode, opcode, content length), chunks' inner records not.
  std::function<void(uint64_t offset, uint8_t opcode, uint64_t length)> on_record;
  /// A chunk as found (offset of its record); before its messages.
  std::function<void(uint64_t offset, const ChunkInfo&)> on_chunk;
};

/// What a sequential read saw.
struct SequentialResult {
  uint64_t messages = 0;
  uint64_t chunks = 0;
  bool data_end_found = false;
  uint32_t data_crc_computed = 0;
  uint32_t data_crc_stored = 0;  ///< 0 if none
  bool footer_found = false;
};

class Reader {
 public:
  /// Opens path and reads magic and header (InvalidInput if they are not an MCAP's).
  explicit Reader(const std::string& path);
  explicit Reader(std::unique_ptr<Source> source);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  const Header& header() const;
  uint64_t file_size() const;
  const std::string& name() const;

  /// The summary, read through the footer (once; cached). Throws InvalidInput if the file has no
  /// footer (for example truncated by a crash: use recover()), no summary, or a bad summary CRC.
  const Summary& summary();
  /// True if footer and summary can be read; never throws for a bad file.
  bool has_summary();

  /// Reads every record from the start to the footer, in file order, calling visitor. Messages outside
  /// [start_time, end_time] or on other channels are skipped. Throws InvalidInput on the first problem.
  SequentialResult read_sequential(const RecordVisitor& visitor, const ReadOptions& options = {});

  /// Messages in log-time order (ties in file order) through the summary's chunk indexes and each
  /// chunk's message indexes; needs summary().
  void read_indexed(const std::function<void(const Channel&, const MessageView&)>& on_message,
                    const ReadOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactile::mcap
