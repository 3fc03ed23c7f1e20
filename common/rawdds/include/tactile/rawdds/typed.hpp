#pragma once
// Typed Cyclone DDS access to the project's own types (the C types idlc generates), under their ROS 2 wire
// names. Used by the cross-vendor tests to prove a Cyclone process can stand in for any Fast DDS one.
#include <dds/dds.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tactile::rawdds {

/// Descriptor of a project type by ROS 2 name ("tactile_msgs/msg/ContactEvent"), with m_typename set to the
/// wire name ("tactile_msgs::msg::dds_::ContactEvent_"); nullptr for an unknown type.
const dds_topic_descriptor_t* ros_descriptor(std::string_view ros_type);
/// Every project type's ROS 2 name.
std::vector<std::string> known_ros_types();

/// Cyclone's own XCDR1 little-endian serialization of a typed sample, with the encapsulation header.
std::vector<uint8_t> serialize_sample(const dds_topic_descriptor_t* desc, const void* sample);
/// Reads XCDR1 bytes (encapsulation header included; little-endian) into a new typed sample (dds_alloc'ed;
/// release with dds_sample_free(p, desc, DDS_FREE_ALL)). The bytes must be well-formed (trusted input).
void* deserialize_sample(const dds_topic_descriptor_t* desc, std::span<const uint8_t> payload);

}  // namespace tactile::rawdds
