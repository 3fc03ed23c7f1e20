#pragma once
// tactile::inference - the event window shared by the classifier and predictor services (no DDS).
//
// An EventWindow keeps the last ~1 s of one sensor's displacement fields (30 at 30 Hz) with their stamps and
// turns them into the model-rate frames a network reads: sample times counted back from the newest field,
// t_k = t_newest - k * stride / source_rate (k = 0 .. frames-1), which for a regular stream are exactly the
// frames tactile::nn::resample_stream / tactile::dataset::resample pick. Resampling is by stamps, not by count:
// a sample time with no field within `tolerance` of a source period is linearly interpolated between the two
// fields around it (a missing frame). Fields that would corrupt the window are handled here once:
//
//   stamp equal to the newest            -> Duplicate, dropped
//   stamp older than the newest          -> OutOfOrder, dropped (or, if older by more than the window
//                                           length, ResetBackwards: a restarted source; the window restarts)
//   stamp newer by more than max_gap     -> ResetGap: the window restarts with this field
//   grid size changed                    -> ResetGrid: the window restarts with this field
//   grid not the expected (model) size   -> WrongGrid, dropped
//   wrong sizes or a non-finite value    -> Invalid, dropped (so a model never sees NaN)
//
//   tactile::inference::EventWindow w({.stride = 2, .frames = 12, .rows = 30, .cols = 30});
//   if (accepted(w.push(field, stamp_ns)) && w.ready()) { auto s = w.sample(); /* s.frames: 12 fields */ }
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/core/field.hpp"

namespace tactile::inference {

struct WindowConfig {
  double source_rate_hz = 30.0;  ///< nominal rate of the field stream (the paper's f_s)
  double length_s = 1.0;         ///< history kept (the paper's t_w); at least what `frames` x `stride` needs
  int stride = 2;                ///< model rate = source rate / stride (from the model file)
  int frames = 12;               ///< model-rate frames sample() returns (N_in, from the model file)
  double max_gap_s = 0.2;        ///< a larger gap between consecutive fields restarts the window
  double tolerance = 0.25;       ///< a field within tolerance x source period of a sample time is used as is
  int rows = 0;                  ///< expected grid (the model's); 0: any, taken from the first field
  int cols = 0;
  /// Throws InvalidInput naming the first bad value ("window: stride 0 must be >= 1").
  void validate() const;
  /// Source period in nanoseconds.
  int64_t period_ns() const;
  /// Time from the oldest to the newest sample time, nanoseconds: (frames-1) * stride * period.
  int64_t sample_span_ns() const;
};

enum class PushStatus : uint8_t {
  Accepted,
  ResetGap,
  ResetGrid,
  ResetBackwards,
  Duplicate,
  OutOfOrder,
  WrongGrid,
  Invalid,
};

/// snake_case name of a status ("reset_gap"), used as a Diagnostics counter name.
std::string_view status_name(PushStatus s);
/// The field is now the window's newest (Accepted or one of the resets).
constexpr bool accepted(PushStatus s) { return s <= PushStatus::ResetBackwards; }
constexpr bool is_reset(PushStatus s) { return s == PushStatus::ResetGap || s == PushStatus::ResetGrid || s == PushStatus::ResetBackwards; }

/// Model-rate frames ending at the newest field, oldest first.
struct Sampled {
  std::vector<Field> frames;
  std::vector<int64_t> stamps_ns;  ///< the stamp of the field used, or the sample time of an interpolated frame
  std::vector<uint8_t> interpolated_at;  ///< 1 where the frame was interpolated (no field close to its time)
  int interpolated = 0;                  ///< how many frames were interpolated
};

/// Counts of every push outcome since construction (never cleared by resets).
struct WindowCounters {
  uint64_t accepted = 0;  ///< including the fields that restarted the window
  uint64_t duplicate = 0;
  uint64_t out_of_order = 0;
  uint64_t wrong_grid = 0;
  uint64_t invalid = 0;
  uint64_t reset_gap = 0;
  uint64_t reset_grid = 0;
  uint64_t reset_backwards = 0;
  uint64_t interpolated = 0;  ///< interpolated frames over all sample() calls
  uint64_t samples = 0;       ///< sample() calls
};

class EventWindow {
 public:
  /// Throws InvalidInput if the config is not valid.
  explicit EventWindow(WindowConfig config);

  /// Adds a field stamped stamp_ns (capture time). Never throws for bad input: the status says what happened.
  PushStatus push(const Field& field, int64_t stamp_ns);
  /// Enough history for `frames` sample times (the oldest one is not before the oldest field).
  bool ready() const;
  /// The model-rate frames; throws Error if !ready().
  Sampled sample() const;
  /// Forget every field (the counters stay).
  void clear();

  size_t size() const { return fields_.size(); }
  bool empty() const { return fields_.empty(); }
  int64_t newest_ns() const;  ///< 0 if empty
  int64_t oldest_ns() const;  ///< 0 if empty
  int rows() const { return rows_; }  ///< grid of the fields in the window (0 if empty)
  int cols() const { return cols_; }
  /// What the last reset or drop was about, for logs and Diagnostics ("gap of 0.500 s before stamp ...").
  const std::string& last_event() const { return last_event_; }
  const WindowCounters& counters() const { return counters_; }
  const WindowConfig& config() const { return config_; }

 private:
  struct Entry {
    int64_t stamp_ns;
    Field field;
  };
  void restart(const Field& field, int64_t stamp_ns);
  void trim();

  WindowConfig config_;
  int64_t period_ns_;
  int64_t keep_ns_;
  size_t max_fields_;
  std::deque<Entry> fields_;
  int rows_ = 0;
  int cols_ = 0;
  std::string last_event_;
  mutable WindowCounters counters_;
};

/// Decides which accepted fields trigger an output: the first one after the window becomes ready, then every
/// `every`-th accepted field (every = 2 on a 30 Hz stream: 15 outputs per second, as the authors' node).
class Cadence {
 public:
  /// Throws InvalidInput if every < 1.
  explicit Cadence(int every);
  /// Call once per push with its status and the window's ready() after it; true if an output is due now.
  bool due(PushStatus status, bool ready);
  int every() const { return every_; }

 private:
  int every_;
  int64_t since_ = -1;  ///< accepted fields since the last output; -1: none since the last reset
};

/// An EventWindow and its Cadence: what each service does per sensor. push() returns the model-rate window
/// to run the network on when an output is due.
class EventStream {
 public:
  struct Step {
    PushStatus status;
    std::optional<Sampled> window;  ///< set when an output is due
  };
  /// Throws InvalidInput for a bad config or every < 1.
  EventStream(WindowConfig config, int every) : window_(config), cadence_(every) {}
  Step push(const Field& field, int64_t stamp_ns);
  const EventWindow& window() const { return window_; }
  const Cadence& cadence() const { return cadence_; }

 private:
  EventWindow window_;
  Cadence cadence_;
};

/// Durations (forward times, latencies) collected between two reports, and their percentiles.
class DurationStats {
 public:
  struct Summary {
    uint64_t count = 0;
    int64_t p50_ns = 0;
    int64_t p90_ns = 0;
    int64_t p99_ns = 0;
    int64_t max_ns = 0;
  };
  /// Thread-safe. Keeps at most `capacity` values between two take() calls (the newest are dropped beyond).
  explicit DurationStats(size_t capacity = 10000) : capacity_(capacity) {}
  void add(int64_t ns);
  /// Percentiles of the values since the last take() (which clears them); all zero if none.
  Summary take();
  /// Percentiles of `values` (nearest rank); all zero if empty.
  static Summary summarize(std::vector<int64_t> values);

 private:
  size_t capacity_;
  std::mutex mutex_;
  std::vector<int64_t> values_;
};

}  // namespace tactile::inference
