#pragma once
// The three spellings of a message type name and conversions between them:
//   ROS 2 name     tactile_msgs/msg/DisplacementField        (also accepted short: tactile_msgs/DisplacementField)
//   IDL scoped     tactile_msgs::msg::DisplacementField
//   DDS wire name  tactile_msgs::msg::dds_::DisplacementField_ (what rmw registers with DDS)
// Each function accepts any of the forms and throws tactile::InvalidInput, naming the text, when it is
// none of them (empty components, characters other than letters, digits and '_', a leading digit).
#include <optional>
#include <string>
#include <string_view>

namespace tactile::typesys {

enum class NameForm { kRos, kIdl, kDds };

/// The form a name is written in, or nullopt if it is not a valid type name in any form.
std::optional<NameForm> name_form(std::string_view name);

/// "pkg/msg/Type". A short ROS name "pkg/Type" becomes "pkg/msg/Type".
std::string to_ros_name(std::string_view name);
/// "pkg::msg::Type".
std::string to_idl_name(std::string_view name);
/// "pkg::msg::dds_::Type_".
std::string to_dds_name(std::string_view name);

}  // namespace tactile::typesys
