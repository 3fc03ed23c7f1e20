#pragma once
// Counters of one input or output stream, shared between the DDS callbacks and the Diagnostics reporter.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace tactile::dds {

class StreamStats {
 public:
  void received();
  /// A message was dropped; reason is the first word(s) of the validation failure (its counter name).
  void rejected(const std::string& reason);
  void published();
  /// The middleware lost n samples before they were complete (best effort: missing fragments or sequence
  /// numbers; Fast DDS's SAMPLE_LOST status). They never reached the reader, so received() does not count them.
  void lost(uint64_t n);
  /// Processing latency of one output, nanoseconds (input stamp -> output).
  void latency(int64_t ns);

  struct Snapshot {
    uint64_t received = 0;
    uint64_t published = 0;
    uint64_t rejected = 0;
    uint64_t lost = 0;
    std::map<std::string, uint64_t> rejected_by_reason;
    /// Since the previous snapshot:
    uint64_t received_delta = 0;
    uint64_t published_delta = 0;
    std::vector<int64_t> latencies_ns;
  };
  /// Totals, and the deltas and latencies since the last call (which it clears).
  Snapshot take();

 private:
  std::mutex mutex_;
  Snapshot s_;
  uint64_t last_received_ = 0;
  uint64_t last_published_ = 0;
};

/// p-th percentile (0..100) of values, 0 if empty (sorts a copy).
double percentile(std::vector<int64_t> values, double p);

}  // namespace tactile::dds
