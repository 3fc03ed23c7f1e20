#pragma once
// Backends of tactile-grasp: the same experiments in one process (the libraries) or on the real processes
// (tactile-gripper, tactile-orchestrator and the perception services) over DDS.
#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tactile/grasp/experiment.hpp"

namespace tactile::grasp_tool {

class ExperimentBackend {
 public:
  virtual ~ExperimentBackend() = default;
  virtual std::string source_name() const = 0;
  virtual bool stand_in() const = 0;
  virtual std::string describe() const = 0;
  virtual std::vector<grasp::ContactExperimentRow> contact_experiment(const std::vector<grasp::GraspObject>& objects,
                                                                      int trials, double sigma_mm,
                                                                      const grasp::ExperimentParams& params, uint64_t seed,
                                                                      const std::function<void(int, int)>& progress) = 0;
  virtual grasp::TrialResult contact_trial(const grasp::GraspObject& object, grasp::GraspMode mode, double noise_mm,
                                           const grasp::ExperimentParams& params, uint64_t seed) = 0;
  virtual grasp::TrialResult weights_trial(const grasp::GraspObject& object, grasp::SlipReaction reaction,
                                           const grasp::ExperimentParams& params, uint64_t seed) = 0;
};

/// The libraries in this process with an EventSource (the ground-truth stand-in, or the learned perception).
class InProcessBackend : public ExperimentBackend {
 public:
  InProcessBackend(grasp::EventSource& source, std::string command) : source_(source), command_(std::move(command)) {}
  std::string source_name() const override { return source_.name(); }
  bool stand_in() const override { return source_.is_stand_in(); }
  std::string describe() const override { return command_; }
  std::vector<grasp::ContactExperimentRow> contact_experiment(const std::vector<grasp::GraspObject>& objects, int trials,
                                                              double sigma_mm, const grasp::ExperimentParams& params,
                                                              uint64_t seed,
                                                              const std::function<void(int, int)>& progress) override {
    return grasp::run_contact_experiment(objects, trials, sigma_mm, params, source_, seed, progress);
  }
  grasp::TrialResult contact_trial(const grasp::GraspObject& object, grasp::GraspMode mode, double noise_mm,
                                   const grasp::ExperimentParams& params, uint64_t seed) override {
    return grasp::run_contact_trial(object, mode, noise_mm, params, source_, seed);
  }
  grasp::TrialResult weights_trial(const grasp::GraspObject& object, grasp::SlipReaction reaction,
                                   const grasp::ExperimentParams& params, uint64_t seed) override {
    return grasp::run_weights_trial(object, reaction, params, source_, seed);
  }

 private:
  grasp::EventSource& source_;
  std::string command_;
};

struct ProcessOptions {
  /// Folder of the tactile-* programs (default: beside this program).
  std::string bin_dir;
  /// Perception: "truth" (tactile-gripper publishes ground-truth events itself: a stand-in) or "models"
  /// (camera sim-live + displacement + classifier + predictor processes).
  std::string perception = "truth";
  std::string classifier_model;
  std::string predictor_model;
  std::vector<std::string> sensors = {"left", "right"};
  /// Latency of the stand-in's decisions (truth), s.
  double truth_latency_s = 0.3;
  /// Where the processes' logs go (default OUT/logs).
  std::string log_dir;
};
void add_process_options(CLI::App& app, ProcessOptions& o);

/// Runs the experiments on the real processes: starts them, drives trials with tactile_msgs/Command, reads
/// gripper/state and orchestrator/state.
class ProcessBackend : public ExperimentBackend {
 public:
  /// Starts the processes (the orchestrator with params.controller) and waits until they are on DDS.
  /// Throws IoError if a program is missing, Error if they do not come up.
  ProcessBackend(ProcessOptions options, const grasp::ExperimentParams& params, const std::string& out_dir);
  ~ProcessBackend() override;
  std::string source_name() const override;
  bool stand_in() const override { return options_.perception == "truth"; }
  std::string describe() const override;
  std::vector<grasp::ContactExperimentRow> contact_experiment(const std::vector<grasp::GraspObject>& objects, int trials,
                                                              double sigma_mm, const grasp::ExperimentParams& params,
                                                              uint64_t seed,
                                                              const std::function<void(int, int)>& progress) override;
  grasp::TrialResult contact_trial(const grasp::GraspObject& object, grasp::GraspMode mode, double noise_mm,
                                   const grasp::ExperimentParams& params, uint64_t seed) override;
  grasp::TrialResult weights_trial(const grasp::GraspObject& object, grasp::SlipReaction reaction,
                                   const grasp::ExperimentParams& params, uint64_t seed) override;

 struct Impl;

 private:
  ProcessOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactile::grasp_tool
