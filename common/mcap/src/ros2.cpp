#include "tactile/mcap/ros2.hpp"

#include <yaml-cpp/yaml.h>

#include "tactile/core/error.hpp"

namespace tactile::mcap {

std::string qos_profiles_yaml(const std::vector<Ros2Qos>& publishers) {
  // rosbag2 (Humble) writes every field; durations as {sec, nsec} with "infinite" = max values.
  std::string out;
  const char* inf = "    sec: 2147483647\n    nsec: 4294967295\n";
  for (const auto& q : publishers) {
    out += "- history: " + std::to_string(q.history) + "\n";
    out += "  depth: " + std::to_string(q.depth) + "\n";
    out += "  reliability: " + std::to_string(q.reliability) + "\n";
    out += "  durability: " + std::to_string(q.durability) + "\n";
    out += std::string("  deadline:\n") + inf;
    out += std::string("  lifespan:\n") + inf;
    out += "  liveliness: 1\n";
    out += std::string("  liveliness_lease_duration:\n") + inf;
    out += "  avoid_ros_namespace_conventions: false\n";
  }
  return out;
}

std::vector<Ros2Qos> parse_qos_profiles(const std::string& yaml) {
  std::vector<Ros2Qos> out;
  if (yaml.find_first_not_of(" \t\r\n") == std::string::npos) return out;
  try {
    YAML::Node root = YAML::Load(yaml);
    if (!root.IsSequence()) throw InvalidInput("offered_qos_profiles is not a YAML list: '" + yaml.substr(0, 80) + "'");
    for (const auto& n : root) {
      if (!n.IsMap()) throw InvalidInput("offered_qos_profiles entry is not a map: '" + yaml.substr(0, 80) + "'");
      Ros2Qos q;
      auto get = [&](const char* key, int& v) {
        if (n[key]) {
          // rosbag2 of later releases spells enums as words ("reliable", "keep_last", ...).
          std::string s = n[key].as<std::string>();
          if (s == "keep_last" || s == "reliable" || s == "transient_local")
            v = 1;
          else if (s == "keep_all" || s == "best_effort" || s == "volatile")
            v = 2;
          else if (s == "system_default")
            v = 0;
          else
            v = n[key].as<int>();
        }
      };
      get("history", q.history);
      get("depth", q.depth);
      get("reliability", q.reliability);
      get("durability", q.durability);
      out.push_back(q);
    }
  } catch (const YAML::Exception& e) {
    throw InvalidInput("offered_qos_profiles is not valid YAML (" + std::string(e.what()) + "): '" +
                       yaml.substr(0, 80) + "'");
  }
  return out;
}

std::string ros_topic_from_wire(const std::string& wire) {
  if (wire.rfind("rt/", 0) != 0) return wire;
  std::string r = "/";  // (not "/" + substr: GCC 12 warns falsely about that, PR 105651)
  r.append(wire, 3, std::string::npos);
  return r;
}

std::string wire_topic_from_ros(const std::string& topic) {
  if (topic.rfind("rt/", 0) == 0) return topic;
  std::string r = "rt/";
  r.append(topic, topic.rfind('/', 0) == 0 ? 1 : 0, std::string::npos);
  return r;
}

}  // namespace tactile::mcap
