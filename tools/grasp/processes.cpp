#include "processes.hpp"

#include "tactile/core/error.hpp"

namespace tactile::grasp_tool {

void add_process_options(CLI::App& app, ProcessOptions& o) {
  app.add_option("--bin-dir", o.bin_dir, "Folder of the tactile-* programs (default: beside tactile-grasp)");
  app.add_option("--perception", o.perception, "truth (ground-truth stand-in events from the gripper simulator) or models")
      ->check(CLI::IsMember({"truth", "models"}));
  app.add_option("--classifier-model", o.classifier_model, "--perception models: classifier model file");
  app.add_option("--predictor-model", o.predictor_model, "--perception models: predictor model file");
}

struct ProcessBackend::Impl {};

ProcessBackend::ProcessBackend(ProcessOptions options) : options_(std::move(options)) {
  throw Error("the multi-process backend is not implemented yet: use --in-process");
}
ProcessBackend::~ProcessBackend() = default;
std::string ProcessBackend::source_name() const { return options_.perception; }
std::string ProcessBackend::describe() const { return "tactile-grasp"; }
std::vector<grasp::ContactExperimentRow> ProcessBackend::contact_experiment(const std::vector<grasp::GraspObject>&, int,
                                                                            double, const grasp::ExperimentParams&,
                                                                            uint64_t, const std::function<void(int, int)>&) {
  return {};
}
grasp::TrialResult ProcessBackend::contact_trial(const grasp::GraspObject&, grasp::GraspMode, double,
                                                 const grasp::ExperimentParams&, uint64_t) {
  return {};
}
grasp::TrialResult ProcessBackend::weights_trial(const grasp::GraspObject&, grasp::SlipReaction,
                                                 const grasp::ExperimentParams&, uint64_t) {
  return {};
}

}  // namespace tactile::grasp_tool
