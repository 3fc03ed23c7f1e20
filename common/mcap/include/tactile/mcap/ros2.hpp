#pragma once
// The ros2 profile's conventions: the offered_qos_profiles channel metadata (YAML, as rosbag2 writes it,
// with rmw's numeric enum values) and topic/type name helpers.
#include <cstdint>
#include <string>
#include <vector>

namespace tactile::mcap {

/// The QoS of one publisher as rosbag2 stores it. Values are rmw's: history 1 keep last / 2 keep all;
/// reliability 1 reliable / 2 best effort; durability 1 transient local / 2 volatile.
struct Ros2Qos {
  int history = 1;
  int depth = 10;
  int reliability = 1;
  int durability = 2;
  bool reliable() const { return reliability == 1; }
  bool transient_local() const { return durability == 1; }
  bool operator==(const Ros2Qos&) const = default;
};

/// The metadata value for a channel's publishers, e.g. "- history: 1\n  depth: 10\n  reliability: 1 ...".
std::string qos_profiles_yaml(const std::vector<Ros2Qos>& publishers);
/// Parses that YAML (rosbag2's own files too). Throws InvalidInput naming the text on malformed input;
/// an empty string gives no profiles.
std::vector<Ros2Qos> parse_qos_profiles(const std::string& yaml);

/// "/tactile/left/image_raw" for wire name "rt/tactile/left/image_raw"; other names unchanged.
std::string ros_topic_from_wire(const std::string& wire);
/// "rt/tactile/left/image_raw" for "/tactile/left/image_raw" or "tactile/left/image_raw".
std::string wire_topic_from_ros(const std::string& topic);

}  // namespace tactile::mcap
