#pragma once
// Dataset generation for `tactile dataset`: simulated episodes of the 7 classes -> (by default) the real
// displacement pipeline (render -> tactile::tracking detect/track/interpolate) -> labelled 30-frame windows
// in the tactile::dataset format. Deterministic: the same options give the same file, for any thread count.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/sim/simulator.hpp"

namespace tactile::datagen {

enum class Source : uint8_t {
  Pipeline,     ///< rendered images through tactile::tracking::Pipeline, as the services see them
  GroundTruth,  ///< the simulator's ground-truth field (with its sensor noise model); no rendering
};

struct GenerateOptions {
  int per_class = 950;           ///< training-object windows per class (the paper: 6650 = 7 x 950)
  int held_out_per_class = 100;  ///< windows per class on the held-out objects (split HeldOut)
  double validation_fraction = 0.1;
  Source source = Source::Pipeline;
  sim::SensorModel sensor = sim::SensorModel::fv640();
  sim::RenderOptions render = sim::RenderOptions::typical();
  std::string preset = "typical";  ///< recorded in the metadata
  uint64_t seed = 1;               ///< episode seeds derive from it
  uint64_t split_seed = 1;         ///< seed of the stratified 9:1 split
  /// Only these classes (empty: all 7). A window keeps its seed and split whichever classes are chosen, so
  /// a subset is the same episodes as the full set's windows of those classes (the predictors train on 4).
  std::vector<EventClass> classes;
  int threads = 1;
  bool progress = true;
  std::string command_line;  ///< recorded in the metadata
  void validate() const;
};

struct GenerateReport {
  uint64_t samples = 0;
  std::array<uint64_t, kNumEventClasses> per_class{};
  uint64_t validation = 0, held_out = 0;
  /// Window frames for which the pipeline had no measurement (no reference / bad input): stored as zero.
  uint64_t unmeasured_frames = 0;
  double seconds = 0;
};

/// The seed of sample j of class c (set 0: training objects, 1: held-out objects).
uint64_t sample_seed(uint64_t base, int set, int c, int j);

/// Writes the dataset to path (tactile::dataset format). Throws InvalidInput on bad options, IoError if the
/// file cannot be written.
GenerateReport generate_dataset(const GenerateOptions& options, const std::filesystem::path& path);

}  // namespace tactile::datagen
