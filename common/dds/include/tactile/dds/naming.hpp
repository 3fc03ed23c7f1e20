#pragma once
// ROS 2 naming on the wire: topic "tactile/left/events" travels as "rt/tactile/left/events"; the type
// tactile_msgs/msg/ContactEvent as "tactile_msgs::msg::dds_::ContactEvent_".
#include <string>
#include <string_view>

#include "tactile/core/parse.hpp"

namespace tactile::dds {

/// "tactile/left/image_raw" or "/tactile/left/image_raw" -> "rt/tactile/left/image_raw".
/// Throws InvalidInput for names ROS 2 would reject (empty, "//", characters outside [A-Za-z0-9_/~{}],
/// a token starting with a digit, a trailing '/').
std::string ros_topic(std::string_view name);
/// "rt/tactile/left/image_raw" -> "tactile/left/image_raw"; names without "rt/" come back unchanged.
std::string strip_ros_prefix(std::string_view dds_topic);
/// Joins a namespace and a relative name: ("tactile/left", "events") -> "tactile/left/events".
std::string join(std::string_view ns, std::string_view name);
/// The per-sensor namespace: "left" -> "tactile/left".
std::string sensor_namespace(std::string_view sensor);
/// Topic of a sensor stream: sensor_topic("left", "displacement") -> "tactile/left/displacement".
std::string sensor_topic(std::string_view sensor, std::string_view leaf);
/// Checks a sensor name (a single ROS name token). Throws InvalidInput naming the bad value.
void check_sensor_name(std::string_view sensor);

/// "tactile_msgs/msg/ContactEvent" -> "tactile_msgs::msg::dds_::ContactEvent_".
std::string dds_type_name(std::string_view ros_type);
/// "tactile_msgs::msg::dds_::ContactEvent_" -> "tactile_msgs/msg/ContactEvent"; other names unchanged.
std::string ros_type_name(std::string_view dds_type);

/// Domain id from ROS_DOMAIN_ID (default 0). Throws InvalidInput if it is not an integer in 0..232.
using tactile::domain_from_environment;

}  // namespace tactile::dds
