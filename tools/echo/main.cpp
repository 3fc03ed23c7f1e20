// tactile echo TOPIC: prints the messages of a topic as YAML, like `ros2 topic echo`.
#include <cstdio>

#include "tactile/cli/main.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/rawdds/subscribe.hpp"
#include "tactile/typesys/typesys.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile echo", [&] {
    CLI::App app{"Print the messages published on a topic, decoded with the project's IDL types, as YAML (like\n"
                 "`ros2 topic echo`) or JSON. The type is learnt from discovery."};
    std::string topic, type, qos_name;
    int domain = -1, count = 0;
    bool once = false, full = false, json = false, no_arr = false, raw = false;
    double wait_s = 10;
    app.add_option("topic", topic, "topic name, e.g. tactile/left/events")->required();
    tactile::cli::add_domain_option(app, domain);
    app.add_flag("--once", once, "print one message and exit");
    app.add_option("-n,--count", count, "exit after this many messages")->check(CLI::PositiveNumber);
    app.add_flag("--full", full, "print long arrays and strings completely (default: truncate at 128)");
    app.add_flag("--no-arr", no_arr, "print array lengths instead of their contents");
    app.add_flag("--json", json, "one JSON object per line instead of YAML");
    app.add_flag("--raw", raw, "print the serialized bytes as hex instead of decoding them");
    app.add_option("--type", type, "ROS 2 type name; skips waiting for discovery (e.g. tactile_msgs/msg/ContactEvent)");
    app.add_option("--qos", qos_name, "reader QoS preset sensor|reliable|state (default: compatible with the publishers)")
        ->check(CLI::IsMember({"sensor", "reliable", "state"}));
    app.add_option("-w,--wait", wait_s, "seconds to wait for a publisher to appear (default 10)")->check(CLI::NonNegativeNumber);
    tactile::cli::parse(app, argc, argv);
    if (once) count = 1;

    const auto& registry = tactile::typesys::TypeRegistry::builtin();
    std::optional<std::string> wire_type;
    if (!type.empty()) wire_type = registry.at(type).dds_name();
    std::optional<tactile::rawdds::Qos> qos;
    if (!qos_name.empty()) qos = tactile::rawdds::qos_from_name(qos_name);

    tactile::install_shutdown_handlers();
    tactile::rawdds::Participant p(domain >= 0 ? std::optional<int>(domain) : std::nullopt);
    auto sub = tactile::rawdds::subscribe_discovered(p, topic, std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000)),
                                                     wire_type, qos);
    const tactile::typesys::StructType* st = registry.find(sub.wire_type);
    if (st == nullptr && !raw) {
      throw tactile::Error("topic '" + topic + "' has type '" + sub.wire_type +
                           "', which this build's IDL does not define; use --raw to see its bytes");
    }
    tactile::typesys::TextOptions text;
    text.truncate_length = full ? 0 : 128;
    text.no_arrays = no_arr;
    int printed = 0;
    while (!tactile::shutdown_requested() && (count == 0 || printed < count)) {
      for (auto& s : sub.reader->take(std::chrono::milliseconds(200))) {
        if (raw) {
          for (size_t i = 0; i < s.payload.size(); ++i) std::printf("%02x%s", s.payload[i], (i + 1) % 32 ? " " : "\n");
          std::printf("\n---\n");
        } else {
          try {
            const auto v = tactile::typesys::decode_cdr(*st, s.payload);
            if (json) {
              std::printf("%s\n", tactile::typesys::to_json(v).dump().c_str());
            } else {
              std::printf("%s---\n", tactile::typesys::to_yaml(v, text).c_str());
            }
          } catch (const tactile::InvalidInput& e) {
            std::fprintf(stderr, "tactile echo: a sample on '%s' could not be decoded: %s\n", topic.c_str(), e.what());
          }
        }
        std::fflush(stdout);
        if (count > 0 && ++printed >= count) break;
      }
    }
    return 0;
  });
}
