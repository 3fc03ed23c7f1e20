// tactile pub TOPIC TYPE VALUES: publishes a message given as YAML/JSON, like `ros2 topic pub`.
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <thread>

#include "tactile/cli/main.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/generic.hpp"
#include "tactile/rawdds/rawdds.hpp"
#include "tactile/typesys/typesys.hpp"

namespace {

// YAML (a superset of JSON) -> JSON, guessing scalar kinds the way YAML 1.2 core schema does.
nlohmann::ordered_json to_json(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Sequence: {
      auto a = nlohmann::ordered_json::array();
      for (const auto& e : n) a.push_back(to_json(e));
      return a;
    }
    case YAML::NodeType::Map: {
      auto o = nlohmann::ordered_json::object();
      for (const auto& kv : n) o[kv.first.as<std::string>()] = to_json(kv.second);
      return o;
    }
    case YAML::NodeType::Scalar:
      break;
  }
  const std::string s = n.Scalar();
  if (n.Tag() == "!") return s;  // quoted
  if (s == "true" || s == "True") return true;
  if (s == "false" || s == "False") return false;
  try {
    size_t pos = 0;
    const long long v = std::stoll(s, &pos);
    if (pos == s.size()) return v >= 0 ? nlohmann::ordered_json(static_cast<unsigned long long>(v)) : nlohmann::ordered_json(v);
  } catch (...) {
  }
  try {
    size_t pos = 0;
    const double v = std::stod(s, &pos);
    if (pos == s.size()) return v;
  } catch (...) {
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile pub", [&] {
    CLI::App app{"Publish a message on a topic, given as YAML or JSON (missing fields take their defaults), like\n"
                 "`ros2 topic pub`. Example:\n"
                 "  tactile pub tactile/left/command tactile_msgs/msg/Command '{target: displacement, verb: rereference}' --once"};
    std::string topic, type, values = "{}", vendor = "cyclone", qos_name = "reliable";
    int domain = -1, times = 0;
    double rate = 1.0, wait_s = 2.0;
    bool once = false;
    app.add_option("topic", topic, "topic name")->required();
    app.add_option("type", type, "ROS 2 type name, e.g. tactile_msgs/msg/GripperCommand")->required();
    app.add_option("values", values, "the message as YAML/JSON (default {})");
    tactile::cli::add_domain_option(app, domain);
    app.add_option("-r,--rate", rate, "messages per second (default 1)")->check(CLI::PositiveNumber);
    app.add_flag("-1,--once", once, "publish one message, then exit");
    app.add_option("-t,--times", times, "publish this many messages, then exit")->check(CLI::PositiveNumber);
    app.add_option("--qos", qos_name, "QoS preset sensor|reliable|state (default reliable)")
        ->check(CLI::IsMember({"sensor", "reliable", "state"}));
    app.add_option("--vendor", vendor, "DDS implementation to publish with: cyclone (default) or fastdds")
        ->check(CLI::IsMember({"cyclone", "fastdds"}));
    app.add_option("-w,--wait-matching", wait_s, "seconds to wait for a subscriber before the first message (default 2)")
        ->check(CLI::NonNegativeNumber);
    tactile::cli::parse(app, argc, argv);
    if (once) times = 1;

    const auto& st = tactile::typesys::TypeRegistry::builtin().at(type);
    YAML::Node node;
    try {
      node = YAML::Load(values);
    } catch (const YAML::Exception& e) {
      throw tactile::InvalidInput("the message is not valid YAML/JSON: " + std::string(e.what()));
    }
    const auto value = tactile::typesys::from_json(st, to_json(node).is_null() ? nlohmann::ordered_json::object() : to_json(node));
    const auto bytes = tactile::typesys::encode_cdr(st, value);

    tactile::install_shutdown_handlers();
    const std::optional<int> dom = domain >= 0 ? std::optional<int>(domain) : std::nullopt;
    std::function<void()> send;
    std::function<int()> matched;
    std::unique_ptr<tactile::rawdds::Participant> cp;
    std::unique_ptr<tactile::rawdds::RawTopic> ct;
    std::unique_ptr<tactile::rawdds::RawWriter> cw;
    std::unique_ptr<tactile::dds::Participant> fp;
    std::unique_ptr<tactile::dds::GenericWriter> fw;
    if (vendor == "cyclone") {
      cp = std::make_unique<tactile::rawdds::Participant>(dom);
      ct = std::make_unique<tactile::rawdds::RawTopic>(*cp, "rt/" + topic.substr(topic.front() == '/' ? 1 : 0), st.dds_name());
      cw = std::make_unique<tactile::rawdds::RawWriter>(*cp, *ct, tactile::rawdds::qos_from_name(qos_name));
      send = [&] { cw->write(bytes); };
      matched = [&] { return cw->matched(); };
    } else {
      fp = std::make_unique<tactile::dds::Participant>(tactile::dds::ParticipantOptions{.name = "tactile-pub", .domain = dom});
      fw = std::make_unique<tactile::dds::GenericWriter>(*fp, topic, type, tactile::dds::qos_from_name(qos_name));
      send = [&] { fw->write(bytes); };
      matched = [&] { return fw->matched(); };
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000));
    while (matched() == 0 && std::chrono::steady_clock::now() < until && !tactile::shutdown_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // Matching is seen first by the writer; give the reader's side a moment to match too, or a single
    // message (--once) can be dropped by a reader that does not know the writer yet.
    if (matched() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate));
    auto next = std::chrono::steady_clock::now();
    int sent = 0;
    while (!tactile::shutdown_requested() && (times == 0 || sent < times)) {
      send();
      ++sent;
      std::printf("publishing #%d: %s\n", sent, tactile::typesys::to_json(value).dump().c_str());
      std::fflush(stdout);
      next += period;
      if (times > 0 && sent >= times) break;
      while (std::chrono::steady_clock::now() < next && !tactile::shutdown_requested()) {
        std::this_thread::sleep_until(std::min(next, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let reliable delivery finish
    return 0;
  });
}
