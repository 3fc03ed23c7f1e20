#include "tactile/rawdds/subscribe.hpp"
#include <algorithm>

namespace tactile::rawdds {

std::string wire_topic_name(const std::string& ros_topic) {
  std::string t = ros_topic;
  if (t.rfind("rt/", 0) == 0) return t;
  while (!t.empty() && t.front() == '/') t.erase(0, 1);
  if (t.empty()) throw InvalidInput("topic name is empty");
  return "rt/" + t;
}

DiscoveredSubscription subscribe_discovered(const Participant& p, const std::string& ros_topic,
                                            std::chrono::milliseconds wait, const std::optional<std::string>& wire_type,
                                            const std::optional<Qos>& qos) {
  DiscoveredSubscription s;
  s.wire_topic = wire_topic_name(ros_topic);
  std::vector<Qos> pub_qos;
  if (wire_type) {
    s.wire_type = *wire_type;
  } else {
    Discovery d(p);
    const auto end = std::chrono::steady_clock::now() + wait;
    for (;;) {
      d.update(std::chrono::milliseconds(50));
      std::vector<std::string> types;
      pub_qos.clear();
      for (const auto& e : d.endpoints()) {
        if (!e.is_writer || e.topic != s.wire_topic) continue;
        if (std::find(types.begin(), types.end(), e.type) == types.end()) types.push_back(e.type);
        pub_qos.push_back(e.qos);
      }
      if (types.size() > 1) {
        throw Error("publishers of '" + ros_topic + "' disagree on its type (" + types[0] + " vs " + types[1] + ")");
      }
      if (types.size() == 1) {
        s.wire_type = types[0];
        // Give other publishers of the topic a moment to show up too, so the QoS suits all of them.
        d.update(std::chrono::milliseconds(100));
        break;
      }
      if (std::chrono::steady_clock::now() >= end) {
        throw Error("no publisher of '" + ros_topic + "' appeared on domain " + std::to_string(p.domain()) +
                    " within " + std::to_string(wait.count()) + " ms (is ROS_DOMAIN_ID right? see 'tactile topics')");
      }
    }
  }
  s.qos = qos ? *qos : compatible_reader_qos(pub_qos);
  s.topic = std::make_unique<RawTopic>(p, s.wire_topic, s.wire_type);
  s.reader = std::make_unique<RawReader>(p, *s.topic, s.qos);
  return s;
}

}  // namespace tactile::rawdds
