#pragma once
// A raw subscription to a topic whose type is learnt from discovery, with a QoS every publisher is compatible
// with - what `tactile echo`, `tactile hz` and the recorder need to follow any topic.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "tactile/rawdds/discovery.hpp"
#include "tactile/rawdds/rawdds.hpp"

namespace tactile::rawdds {

struct DiscoveredSubscription {
  std::string wire_topic;  ///< "rt/tactile/left/events"
  std::string wire_type;   ///< "tactile_msgs::msg::dds_::ContactEvent_"
  Qos qos;                 ///< the reader's QoS
  std::unique_ptr<RawTopic> topic;
  std::unique_ptr<RawReader> reader;
};

/// Waits up to `wait` for a publisher of the ROS 2 topic ("tactile/left/events" or "/tactile/left/events"),
/// then subscribes with its type. wire_type, if given, skips waiting for the type (and subscribes at once).
/// Throws Error naming the topic if no publisher appeared, or if publishers disagree on the type.
DiscoveredSubscription subscribe_discovered(const Participant& p, const std::string& ros_topic,
                                            std::chrono::milliseconds wait,
                                            const std::optional<std::string>& wire_type = std::nullopt,
                                            const std::optional<Qos>& qos = std::nullopt);

/// "/tactile/left/events" or "tactile/left/events" -> "rt/tactile/left/events".
std::string wire_topic_name(const std::string& ros_topic);

}  // namespace tactile::rawdds
