#pragma once
// Scripted episodes for the paper's 7 contact-event classes, randomised over objects, directions,
// onsets and magnitudes, at 30 Hz: a lead-in at rest (the tracker's reference), a pre-phase (approach,
// press), then the labelled 1 s window (30 frames) whose class is the episode's label.
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/sim/objects.hpp"
#include "tactile/sim/simulator.hpp"

namespace tactile::sim {

struct EpisodeOptions {
  double fps = 30.0;
  /// Frames at rest, no contact, before anything happens (the tracker takes its reference there).
  int lead_in_frames = 10;
  /// Frames between the lead-in and the window (approach and press for classes in contact at the start).
  int pre_frames = 20;
  /// The labelled window: 30 frames = 1 s at 30 Hz, like the paper.
  int window_frames = 30;
  ObjectSet objects = ObjectSet::Training;
  /// Normal force range, N (the issue: 0-20 N).
  double min_force_n = 1.0;
  double max_force_n = 20.0;
  void validate() const;
  int total_frames() const { return lead_in_frames + pre_frames + window_frames; }
  int window_begin() const { return lead_in_frames + pre_frames; }
};

/// The per-frame script of an episode: contact states plus scene cues.
struct Script {
  EventClass label = EventClass::Noncontact;
  ObjectProps object;
  std::vector<ContactState> states;
  std::vector<SceneCue> cues;
  /// Human-readable parameters ("direction 37 deg, v 12 mm/s, onset 0.30 s, F 6.2 N, ...").
  std::string description;
  /// Commanded direction of slip/rolling (unit vector, image axes) and rotation sign (+1 turns +x
  /// toward +y, clockwise on screen; 0 for classes without rotation); zero vector when not applicable.
  cv::Point2d direction{0, 0};
  int rotation_sign = 0;
  /// Stable episodes with a regrip: the normal force at the window's end over that before the step (1 = none).
  double regrip_gain = 1.0;
};

/// Draws the script of one episode of class label on object from seed (deterministic).
Script make_script(EventClass label, const ObjectProps& object, const EpisodeOptions& options, uint64_t seed);

struct Episode {
  EventClass label = EventClass::Noncontact;
  uint64_t seed = 0;
  Script script;
  int window_begin = 0;
  /// All frames (lead-in, pre-phase, window); images empty if the config does not render.
  std::vector<cv::Mat> images;
  std::vector<FrameTruth> truth;
  /// The labelled window's ground-truth fields (with sensor noise), window_frames of them.
  std::vector<Field> window_fields() const;
};

/// Generates episodes with one Simulator (not thread-safe; use one generator per thread).
class EpisodeGenerator {
 public:
  /// Throws InvalidInput on a bad config or options.
  EpisodeGenerator(SimConfig config, EpisodeOptions options = {});
  /// A random object of the configured set and a random episode of class label, both from seed.
  Episode generate(EventClass label, uint64_t seed);
  /// The same on a given object.
  Episode generate(EventClass label, const ObjectProps& object, uint64_t seed);
  const EpisodeOptions& options() const { return options_; }
  Simulator& simulator() { return sim_; }

 private:
  EpisodeOptions options_;
  Simulator sim_;
};

}  // namespace tactile::sim
