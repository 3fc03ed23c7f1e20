#pragma once
// The paper's grasping experiments (Sec. 4.3) run in one process on GraspWorld + GraspController + an
// EventSource, deterministically:
//   - contact detection: 10 objects x N trials, the target opening is the measured opening plus Gaussian
//     noise (sigma 1 mm); open loop closes to it, closed loop closes until "making contact" -> lift success;
//   - weights: the object is held at the same initial opening, weights are added one by one; how many are
//     held without slip reaction, with reaction to detected slip and to predicted slip.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tactile/grasp/controller.hpp"
#include "tactile/grasp/events.hpp"
#include "tactile/grasp/world.hpp"

namespace tactile::grasp {

struct ExperimentParams {
  WorldParams world;
  ControllerConfig controller;
  /// Simulation and control step, s; the gripper state reaches the controller at gripper_rate_hz.
  double dt_s = 0.005;
  double gripper_rate_hz = 100.0;
  /// Rate at which contact states are given to the event source (the camera's frame rate).
  double camera_rate_hz = 30.0;
  /// A lift succeeds if the object is at least this fraction of the lift height up when the trial ends.
  double lift_success_fraction = 0.9;
  /// Contact experiment: the closed-loop pre-grasp opening is the (noisy) measured opening plus this, mm.
  double pre_grasp_margin_mm = 10.0;
  /// Weights experiment: weight mass and offset from the grasp axis, first weight after holding starts,
  /// interval between weights, most weights, and the initial squeeze (opening = width - squeeze).
  double weight_kg = 0.1;
  double weight_offset_mm = 0.0;
  double first_weight_s = 1.0;
  double weight_interval_s = 2.0;
  int max_weights = 10;
  double initial_squeeze_mm = 1.5;
  /// Keep the per-step log (for plots).
  bool keep_log = false;
  void validate() const;
};

struct TrialSample {
  double t = 0;
  double opening_mm = 0, target_mm = 0, force_n = 0, force_limit_n = 0;
  double lift_mm = 0, slide_mm = 0, rotation_rad = 0, load_kg = 0, shear_ratio = 0;
  Phase phase = Phase::Idle;
  EventClass truth = EventClass::Noncontact;
};

struct TrialResult {
  std::string object;
  GraspMode mode = GraspMode::ClosedLoop;
  SlipReaction reaction = SlipReaction::None;
  double opening_noise_mm = 0.0;
  bool success = false;
  double final_lift_mm = 0.0;
  bool dropped = false;
  double drop_time_s = -1.0;
  int weights_added = 0;
  int weights_held = 0;
  int tightenings = 0;
  int slip_events = 0;
  int slip_forecasts = 0;
  double final_force_n = 0.0;
  Phase final_phase = Phase::Idle;
  std::string reason;
  std::vector<TrialSample> log;
  /// Decisions the controller received (when keep_log), with the time they arrived.
  std::vector<EventInput> events;
  std::vector<double> tighten_times_s;
};

/// One contact-detection trial: open loop to width + noise, or closed loop from width + noise + margin.
TrialResult run_contact_trial(const GraspObject& object, GraspMode mode, double opening_noise_mm,
                              const ExperimentParams& params, EventSource& source, uint64_t seed);
/// One weights trial with the given slip reaction.
TrialResult run_weights_trial(const GraspObject& object, SlipReaction reaction, const ExperimentParams& params,
                              EventSource& source, uint64_t seed);

struct ContactExperimentRow {
  std::string object;
  int trials = 0;
  int open_loop_success = 0;
  int closed_loop_success = 0;
};
/// objects x trials, noise ~ N(0, sigma^2) drawn from seed (the same draws for both modes).
/// progress(i, n) is called after each trial if given.
std::vector<ContactExperimentRow> run_contact_experiment(const std::vector<GraspObject>& objects, int trials,
                                                         double sigma_mm, const ExperimentParams& params,
                                                         EventSource& source, uint64_t seed,
                                                         const std::function<void(int, int)>& progress = {});
/// The opening noise of trial `trial` of object `object_index` (deterministic, platform-independent).
double opening_noise(uint64_t seed, int object_index, int trial, double sigma_mm);

}  // namespace tactile::grasp
