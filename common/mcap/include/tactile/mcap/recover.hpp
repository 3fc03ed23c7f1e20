#pragma once
// Repairing and checking MCAP files.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tactile/mcap/records.hpp"

namespace tactile::mcap {

struct RecoverOptions {
  /// Compression of the rebuilt file; default: that of the first good chunk of the input (zstd if none).
  std::optional<Compression> compression;
  int compression_level = 1;
};

struct RecoverReport {
  uint64_t messages = 0;          ///< messages kept
  uint64_t messages_skipped = 0;  ///< messages whose channel record was lost with a bad chunk
  uint64_t chunks_kept = 0;       ///< good chunks read
  uint64_t chunks_dropped = 0;    ///< chunks with a bad CRC or bad content (framing intact), skipped
  uint64_t schemas = 0;
  uint64_t channels = 0;
  uint64_t metadata = 0;
  uint64_t valid_bytes = 0;  ///< offset where reading stopped
  uint64_t input_bytes = 0;
  bool input_complete = false;  ///< the input had its Data End (only the summary was rebuilt)
  std::string stop_reason;      ///< why reading stopped ("end of data section", "truncated ...")
  uint64_t first_log_time = 0;
  uint64_t last_log_time = 0;
};

/// Reads whatever is intact in input (a file cut by a crash, or with corrupt chunks) and writes output
/// as a complete file with indexes and a summary. Keeps every message of every good chunk, in file
/// order, payloads byte for byte. input and output must differ. Throws InvalidInput if input is not
/// an MCAP file at all (bad magic or header), IoError if a file cannot be read or written.
RecoverReport recover(const std::string& input, const std::string& output, const RecoverOptions& options = {});

/// A full check of a file: structure, every record's framing, chunk CRCs, message indexes against the
/// chunks, data section CRC, summary CRC, statistics and chunk indexes against what the data section
/// holds, trailing magic.
struct DoctorReport {
  bool ok = false;
  std::vector<std::string> problems;  ///< empty when ok
  uint64_t messages = 0;
  uint64_t chunks = 0;
  bool has_summary = false;
};
DoctorReport doctor(const std::string& path);

}  // namespace tactile::mcap
