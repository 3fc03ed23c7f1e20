#pragma once
// The idlc-generated topic descriptors of every project type, by ROS 2 type name (generated table).
// Their m_typename is the IDL scoped name (pkg::msg::T); tactile::rawdds makes copies carrying the ROS 2 wire
// name (pkg::msg::dds_::T_), since idlc has no option for it.
#include <dds/dds.h>

#include <string_view>
#include <vector>

namespace tactile::idl {

struct CycloneDescriptor {
  std::string_view ros_name;  ///< e.g. "tactile_msgs/msg/ContactEvent"
  const dds_topic_descriptor_t* descriptor;
};

const std::vector<CycloneDescriptor>& cyclone_descriptors();

}  // namespace tactile::idl
