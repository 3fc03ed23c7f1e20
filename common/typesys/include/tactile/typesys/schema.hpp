#pragma once
// Message definitions as MCAP's ros2 profile stores them (schema encoding "ros2msg"), in the layout
// rosbag2 writes: the main type's .msg text first; then, for each dependency (depth first, each once,
// a type's direct dependencies in name order) a line "\n", a line of 80 '=', a line "MSG: pkg/Type" and
// that type's .msg text. Field lines are "<type> <name>" with ROS 2 .msg spellings: int32, uint8,
// float32, float64, bool, byte, string, string<=N, uint8[] (sequence), float32[7] (array), T[<=N]
// (bounded sequence), builtin_interfaces/Time (nested types as pkg/Type).
#include <string>

#include "tactile/typesys/types.hpp"

namespace tactile::typesys {

struct SchemaOptions {
  /// Carry the IDL comments over as .msg "#" comments (type documentation first, then each member's
  /// comment block above its line), as real .msg files and rosbag2 schemas have them.
  bool comments = true;
};

/// The .msg text of one type alone: one "<type> <name>\n" line per member (with "# ..." comment lines).
std::string msg_definition(const StructType& type, const SchemaOptions& options = {});

/// The complete ros2msg schema of a type (its text and all its dependencies).
std::string ros2msg_schema(const StructType& type, const SchemaOptions& options = {});

/// The schema name MCAP's ros2 profile uses: the ROS 2 name, "tactile_msgs/msg/DisplacementField".
inline const std::string& ros2msg_schema_name(const StructType& type) { return type.ros_name(); }

}  // namespace tactile::typesys
