#pragma once
// tactile::dataset - labelled sequences of displacement fields on disk (format: docs/dataset-format.md).
//
// A sample is one labelled 1 s window at the source rate (30 Hz: 30 frames of 30x30 tactile::Field, oldest
// first), exactly as the displacement pipeline produced it. Nothing is resampled on disk: the paper's
// stride-2 resampling to 15 frames and the choice of the last N_in frames happen when a model reads the
// window (see resample() below and tactile::nn), so one file serves every N_in and stride.
//
// A file holds many samples in zstd-compressed chunks with CRC-32 checksums, a versioned header with free
// key/value metadata, and a footer with the chunk index. Writer is incremental (a generator adds samples as
// it makes them); it writes "<path>.partial" and renames it to <path> on close(), so a reader never sees a
// half-written file under the final name. read_dataset() rejects truncated or corrupt files with an
// InvalidInput that names the file, the byte offset and what was wrong.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/core/field.hpp"

namespace tactile::dataset {

/// Which part of the dataset a sample belongs to. Values are stored on disk: never reorder.
enum class Split : uint8_t {
  Train = 0,       ///< training objects, training part of the 9:1 split
  Validation = 1,  ///< training objects, validation part of the 9:1 split
  HeldOut = 2,     ///< objects never seen in training (generalisation test)
};
std::string_view split_name(Split s);  ///< "train", "validation", "held_out"
/// Accepts "train", "validation" (or "val"), "held_out" (or "heldout", "held-out"); nullopt otherwise.
std::optional<Split> split_from_name(std::string_view name);

/// One labelled window.
struct Sample {
  EventClass label = EventClass::Noncontact;
  Split split = Split::Train;
  std::string object;       ///< object name (e.g. "sphere_20mm"); empty if unknown
  uint64_t seed = 0;        ///< generator seed that reproduces this sample (0 if not generated)
  float rate_hz = 30.f;     ///< frame rate of `frames`
  std::vector<Field> frames;  ///< oldest first; all frames have the same rows x cols and bounds
  bool operator==(const Sample&) const = default;
};

/// Free-form description of the whole file, e.g. {"generator", "tactile dataset --per-class 950"},
/// {"source", "pipeline"}, {"seed", "1"}. Keys and values are UTF-8 without '\n' or '\0'.
using Metadata = std::map<std::string, std::string>;

struct Dataset {
  Metadata metadata;
  std::vector<Sample> samples;
  /// Samples of one split (copies of pointers into samples).
  std::vector<const Sample*> of_split(Split s) const;
};

/// Format version this library writes. Readers accept exactly the versions they know.
constexpr uint32_t kFormatVersion = 1;

struct WriterOptions {
  int samples_per_chunk = 64;  ///< a chunk is compressed and written when this many samples are buffered
  int zstd_level = 3;          ///< 1..19
};

/// Incremental writer. Not thread-safe: call from one thread.
class Writer {
 public:
  /// Creates "<path>.partial" (parent folders must exist). Throws IoError if it cannot.
  explicit Writer(std::filesystem::path path, Metadata metadata = {}, WriterOptions options = {});
  ~Writer();  ///< calls close(); errors there are logged, not thrown
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Adds one sample. Throws InvalidInput if it has no frames, frames of different sizes, a size that
  /// does not match dx/dy lengths, a non-finite value, or an object name longer than 65535 bytes.
  void add(const Sample& sample);
  /// Writes the buffered samples as a chunk now (data reaches the OS; a crash keeps what was flushed,
  /// recoverable with ReadOptions::allow_truncated).
  void flush();
  /// Flushes, writes the footer, fsyncs and renames to the final path. Idempotent.
  void close();
  uint64_t count() const { return count_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_;
  uint64_t count_ = 0;
};

/// Writes a whole dataset at once.
void write_dataset(const std::filesystem::path& path, const Dataset& dataset, WriterOptions options = {});

struct ReadOptions {
  /// Accept a file without footer (a writer that crashed) and return the complete, checksum-valid chunks
  /// before the damage; a corrupt complete chunk is still an error.
  bool allow_truncated = false;
  /// Decompression threads (chunks are independent). 0: hardware concurrency, at most 2.
  int threads = 0;
};

/// Reads a whole file. Throws IoError if it cannot be read, InvalidInput if it is not a dataset, has an
/// unknown version, is truncated or fails a checksum (the message names path, offset and cause).
Dataset read_dataset(const std::filesystem::path& path, ReadOptions options = {});

/// Reads a file one chunk at a time, in file order, handing each sample to `visit` (which may move from it);
/// at most one chunk's samples are in memory, so a summary of a file larger than memory works. Returns the
/// file's metadata. The same checks and errors as read_dataset (options.threads is not used); a truncated
/// file is refused before any sample is visited unless options.allow_truncated.
Metadata for_each_sample(const std::filesystem::path& path, const std::function<void(Sample&)>& visit,
                         ReadOptions options = {});

/// Header and counts only (reads the header and footer, not the chunks).
struct Summary {
  uint32_t version = 0;
  Metadata metadata;
  uint64_t samples = 0;
  uint64_t chunks = 0;
  uint64_t file_bytes = 0;
};
Summary read_summary(const std::filesystem::path& path);

/// Whether the file starts with a dataset's magic (cheap: reads 8 bytes; says nothing of the rest). False for a
/// file that cannot be opened.
bool is_dataset_file(const std::filesystem::path& path);

/// The paper's resampling: every stride-th frame counted back from the newest one (so the newest frame is
/// always kept; 30 frames, stride 2 -> frames 1, 3, ..., 29), oldest first.
std::vector<Field> resample(std::span<const Field> frames, int stride = 2);

/// A deterministic 9:1 train/validation assignment: returns Split::Validation for about `fraction` of the
/// samples, chosen by a seeded shuffle per class (stratified), Split::Train for the others. Samples whose
/// split is HeldOut keep it. Used by generators and by tools that import data without a split.
void assign_validation_split(std::vector<Sample>& samples, uint64_t seed, double fraction = 0.1);

}  // namespace tactile::dataset
