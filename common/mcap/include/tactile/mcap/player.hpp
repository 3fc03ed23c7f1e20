#pragma once
// Playback timing of an MCAP file, without any DDS: messages come out in log-time order at the moments
// their log times say (scaled by rate), from a read-ahead thread so decompressing a chunk never delays
// a message. The caller's publish callback does the sending (tactile-replay: raw DDS writers).
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tactile/mcap/reader.hpp"

namespace tactile::mcap {

struct PlayOptions {
  double rate = 1.0;  ///< 2.0 plays twice as fast; must be > 0
  bool loop = false;  ///< start again at the end (until stopped)
  /// Skip this much log time from the start of the selection (or of the file) before playing.
  int64_t start_offset_ns = 0;
  /// Absolute log-time range to play (default: everything).
  uint64_t start_time = 0;
  uint64_t end_time = std::numeric_limits<uint64_t>::max();
  std::set<uint16_t> channels;  ///< empty: all
  /// Bytes of messages read ahead of the clock (at least one message is always buffered).
  size_t read_ahead_bytes = 64u << 20;
  /// The last part of each wait is spun instead of slept, for sub-millisecond accuracy.
  int64_t spin_ns = 300'000;
  /// > 0: play from a SCHED_FIFO thread of this priority (1..99; needs CAP_SYS_NICE, else a warning and
  /// normal scheduling). On a loaded machine this is what keeps the timing error under a millisecond.
  int realtime_priority = 0;
};

/// One message handed to the publish callback.
struct PlayedMessage {
  const Channel* channel = nullptr;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  const std::vector<uint8_t>* data = nullptr;
  int64_t scheduled_ns = 0;  ///< monotonic time the message was due
  int loop = 0;              ///< 0 for the first pass
};

struct PlayStats {
  uint64_t messages = 0;
  int loops = 0;
  /// Publish time minus due time of each message, ns (callback entry), in play order.
  std::vector<int64_t> lateness_ns;
  double duration_s = 0;  ///< log-time span of the selection
};

class Player {
 public:
  /// reader must have a summary (Reader::summary()); throws InvalidInput otherwise or for bad options.
  Player(Reader& reader, PlayOptions options);
  /// Plays until the end (or forever with loop) or until stop becomes true (checked at least every 50 ms).
  /// publish is called in the calling thread. progress (optional) is called about every 100 ms with the
  /// log-time position in ns from the start of the selection.
  PlayStats play(const std::function<void(const PlayedMessage&)>& publish, const std::atomic<bool>& stop,
                 const std::function<void(uint64_t position_ns, uint64_t messages)>& progress = {});
  /// First and last log time of the selection (after start offset and range).
  uint64_t first_time() const { return first_; }
  uint64_t last_time() const { return last_; }

 private:
  Reader& reader_;
  PlayOptions opt_;
  uint64_t first_ = 0;
  uint64_t last_ = 0;
};

/// Percentile (0..100) of values (copied and sorted); 0 for none.
int64_t percentile(std::vector<int64_t> values, double p);

}  // namespace tactile::mcap
