#pragma once
// The bookkeeping of tactile-label, free of windows and DDS: a ring of the latest fields, labelled
// windows cut from it shifted back by the operator's reaction delay, undo, per-class counts, the dataset
// file, and the scripted key presses used by tests.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/core/field.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dataset/dataset.hpp"

namespace tactile::label {

/// One key press of a script: key at t seconds of stream time (since the first frame's stamp).
struct ScriptedKey {
  char key = 0;
  double t = 0.0;
};
/// "1@2.0,u@3.0,q@5" -> keys in time order. Keys: 1..7, u, r, p, s, q. Throws InvalidInput naming the item.
std::vector<ScriptedKey> parse_keys(const std::string& text);

/// Frames of delay for a reaction time: round(delay_ms * rate / 1000) (100 ms at 30 Hz: 3 frames).
int delay_frames(double delay_ms, double rate_hz);

struct LabelOptions {
  int window_frames = 30;
  int delay_frames = 3;
  int target_per_class = 500;
  /// Samples kept back from the file so they can be undone (u); older ones are written.
  int undo_depth = 10;
  float rate_hz = 30.f;
  std::string object;
  dataset::Split split = dataset::Split::Train;
  /// Frames further apart than this (stamps) inside a window: frames were lost there; the window is refused.
  int64_t max_gap_ns = 250'000'000;
};

/// A processed frame: its field and whether the field is a measurement (a reference exists).
struct FieldFrame {
  Field field;
  Stamp stamp;
  uint64_t index = 0;
  bool valid = false;
};

/// What happened on a key press, for the screen and the log.
struct Action {
  bool ok = false;
  std::string message;
  EventClass label = EventClass::Noncontact;
  uint64_t press_index = 0;
  uint64_t first_index = 0;
  uint64_t last_index = 0;
  Stamp press_stamp, first_stamp, last_stamp;
};

class Labeller {
 public:
  /// Opens the dataset file (resume: the samples already in it are kept and counted). Throws IoError /
  /// InvalidInput (a resume file that is not a dataset).
  Labeller(std::filesystem::path output, LabelOptions options, bool resume, dataset::Metadata metadata);
  ~Labeller();  ///< close()
  Labeller(const Labeller&) = delete;
  Labeller& operator=(const Labeller&) = delete;

  /// Adds the newest processed frame.
  void push(FieldFrame frame);
  /// Labels the window ending delay_frames before the newest frame with class c.
  Action label(EventClass c);
  /// Removes the last labelled sample (if still within undo_depth).
  Action undo();
  /// Drops the frames held (after a new tracking reference: older fields are no longer comparable).
  void clear_frames() { ring_.clear(); }
  /// Writes the pending samples and closes the file (idempotent).
  void close();

  int count(EventClass c) const { return counts_[static_cast<size_t>(c)]; }
  int total() const;
  const LabelOptions& options() const { return options_; }
  uint64_t frames_seen() const { return frames_seen_; }
  const std::filesystem::path& output() const { return output_; }

 private:
  void commit_oldest();
  std::filesystem::path output_;
  LabelOptions options_;
  std::unique_ptr<dataset::Writer> writer_;
  std::deque<FieldFrame> ring_;
  std::deque<dataset::Sample> pending_;
  std::vector<int> counts_ = std::vector<int>(kNumEventClasses, 0);
  uint64_t frames_seen_ = 0;
  bool closed_ = false;
};

/// A CSV log of every action: action,class,ok,press_frame,first_frame,last_frame,press_ns,first_ns,last_ns,message.
class ActionLog {
 public:
  explicit ActionLog(const std::string& path);  ///< empty path: no log. Throws IoError.
  void write(const std::string& action, const Action& a);

 private:
  std::ofstream out_;
};

}  // namespace tactile::label
