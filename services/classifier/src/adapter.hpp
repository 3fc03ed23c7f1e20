#pragma once
// The classifier service's one adapter between plain inference types and IDL messages.
#include <string>

#include "tactile/dds/messages.hpp"
#include "tactile/inference/classify.hpp"

namespace tactile::services::detail {

tactile_msgs::msg::ContactEvent to_event_msg(const inference::Decision& d, const std::string& sensor,
                                             const std::string& frame_id, const std::string& model_name);

}  // namespace tactile::services::detail
