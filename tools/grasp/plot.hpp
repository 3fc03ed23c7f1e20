#pragma once
// Time-series plot of one grasp trial (opening, force, lift, events) as a PNG.
#include <string>

#include "tactile/grasp/experiment.hpp"

namespace tactile::grasp_tool {

/// Draws the trial's log (needs keep_log) into a PNG at path. Throws IoError if it cannot be written,
/// InvalidInput if the trial has no log.
void plot_trial(const grasp::TrialResult& trial, const std::string& title, const std::string& path);

}  // namespace tactile::grasp_tool
