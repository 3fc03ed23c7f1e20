#pragma once
// Contact sheets and videos of simulated episodes (the tactile-sim tool's work, kept out of main()).
#include <filesystem>
#include <string>
#include <vector>

#include "tactile/sim/episode.hpp"

namespace tactile::simtool {

struct SheetOptions {
  int episodes = 2;    // episodes (rows of pictures) per class
  int columns = 8;     // frames shown per episode, evenly over the window
  int tile_width = 240;
  uint64_t seed = 1;
  /// Add a row with the HSV fields measured by the run-time pipeline (tactile::tracking) on the frames.
  bool tracked = false;
};

/// Writes one PNG contact sheet for class label: per episode a row of raw frames, a row of the same frames
/// with the ground-truth displacement arrows, and a row of the HSV fields over the window. Returns its path.
std::filesystem::path write_sheet(sim::EpisodeGenerator& gen, EventClass label, const SheetOptions& options,
                                  const std::filesystem::path& dir);

struct VideoOptions {
  int episodes_per_class = 3;
  uint64_t seed = 1;
  double fps = 30.0;
  /// Optional per-frame ground-truth CSV (frame, episode, label, marker, ref and current px, visible).
  std::filesystem::path truth_csv;
  bool quiet = false;
};

/// Writes the episodes of the given classes one after another into a video (.avi: MJPG, .mp4/.m4v: mp4v).
/// Returns the number of frames written. Throws IoError if the file cannot be written.
int write_video(sim::EpisodeGenerator& gen, const std::vector<EventClass>& classes, const VideoOptions& options,
                const std::filesystem::path& file);

/// Runs the run-time tracking pipeline over an episode's images (reference on the lead-in, as the dataset tool
/// does) and prints per window frame: the largest true and tracked displacement, their RMS difference, the
/// markers tracked / filled / expected and the tracker's status. If picture is given, writes the frame whose field
/// is farthest from the truth there, with the tracked (green / red filled) and true (blue) markers. markers > 0:
/// then, for that many frames whose field is farthest from the true markers' field, the reference markers whose
/// displacement is more than 1 px off their true marker's (or that are no marker), with the tracker's verdict.
void print_tracked_fields(const sim::Episode& ep, const std::filesystem::path& picture = {}, int markers = 0);

}  // namespace tactile::simtool
