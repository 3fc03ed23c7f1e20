// tactile topics: the topics on the domain, like `ros2 topic list -v`.
#include <cstdio>

#include "tactile/cli/main.hpp"
#include "tactile/rawdds/discovery.hpp"

namespace {

std::string ros_type(const std::string& t) {
  const auto pos = t.find("::dds_::");
  if (pos == std::string::npos || t.empty() || t.back() != '_') return t;
  const auto a = t.find("::");
  return t.substr(0, a) + "/" + t.substr(a + 2, pos - a - 2) + "/" + t.substr(pos + 8, t.size() - pos - 9);
}

std::string ros_name(const std::string& wire) { return wire.rfind("rt/", 0) == 0 ? "/" + wire.substr(3) : wire; }

}  // namespace

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile topics", [&] {
    CLI::App app{"List the topics on the DDS domain with their types and publisher/subscriber counts.\n"
                 "Discovery takes a moment: topics that appear within --wait are shown."};
    int domain = -1;
    double wait_s = 1.5;
    bool verbose = false, all = false, plain = false;
    tactile::cli::add_domain_option(app, domain);
    app.add_option("-w,--wait", wait_s, "seconds to listen for discovery (default 1.5)")->check(CLI::Range(0.0, 3600.0));
    app.add_flag("-v,--verbose", verbose, "show type, counts and publisher QoS (like ros2 topic list -v)");
    app.add_flag("-a,--all", all, "also show non-ROS topics (without the rt/ prefix)");
    app.add_flag("--wire", plain, "print wire names (rt/..., pkg::msg::dds_::T_) instead of ROS 2 names");
    tactile::cli::parse(app, argc, argv);

    tactile::rawdds::Participant p(domain >= 0 ? std::optional<int>(domain) : std::nullopt);
    tactile::rawdds::Discovery d(p);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000));
    while (std::chrono::steady_clock::now() < deadline) d.update(std::chrono::milliseconds(100));
    int shown = 0;
    for (const auto& t : d.topics()) {
      const bool ros = t.topic.rfind("rt/", 0) == 0;
      if (!ros && !all) continue;
      const std::string name = plain ? t.topic : ros_name(t.topic);
      std::string types;
      for (const auto& ty : t.types) types += (types.empty() ? "" : ", ") + (plain ? ty : ros_type(ty));
      if (verbose) {
        std::printf("%s [%s] %d publisher%s, %d subscriber%s%s\n", name.c_str(), types.c_str(), t.publishers,
                    t.publishers == 1 ? "" : "s", t.subscribers, t.subscribers == 1 ? "" : "s",
                    t.types.size() > 1 ? "  (TYPE MISMATCH)" : "");
        for (const auto& q : t.publisher_qos) std::printf("    publisher QoS: %s\n", tactile::rawdds::describe(q).c_str());
      } else {
        std::printf("%s\n", name.c_str());
      }
      ++shown;
    }
    if (shown == 0) std::fprintf(stderr, "no topics seen on domain %d within %.1f s\n", p.domain(), wait_s);
    return 0;
  });
}
