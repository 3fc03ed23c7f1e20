#pragma once
// Contact-event classes named on a command line: `--class stable --class all`, `--classes stable,noncontact`.
#include <string>
#include <vector>

#include "tactile/core/events.hpp"

namespace tactile::cli {

/// Each name is a class's snake_case name, its id (0-6) or "all" (the 7 in order). Throws InvalidInput
/// "<option> '<name>' is not a class (all, translational_slip, ..., or an id 0-6)" for anything else.
std::vector<EventClass> event_classes(const std::vector<std::string>& names, const std::string& option);

}  // namespace tactile::cli
