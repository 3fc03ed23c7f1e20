// tactile replay: publishes an MCAP recording on DDS with its recorded timing, payloads byte for byte,
// like `ros2 bag play`.
#include "tactile/cli/main.hpp"

#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <map>
#include <memory>
#include <regex>
#include <thread>

#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/core/time.hpp"
#include "tactile/mcap/player.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/mcap/ros2.hpp"
#include "tactile/rawdds/rawdds.hpp"
#include "tactile/typesys/names.hpp"

namespace {

using namespace tactile;

struct Out {
  std::string topic;  // ROS 2 name after remapping
  std::unique_ptr<rawdds::RawTopic> dds_topic;
  std::unique_ptr<rawdds::RawWriter> writer;
  rawdds::Qos qos;
  uint64_t sent = 0;
};

/// QoS for replaying a channel: what its recorded publishers offered (reliable / transient local only if
/// all of them were), else ROS 2's default (reliable, volatile, keep last 10).
rawdds::Qos qos_from_metadata(const mcap::Channel& c) {
  rawdds::Qos q{true, false, 10};
  auto it = c.metadata.find("offered_qos_profiles");
  if (it == c.metadata.end()) return q;
  auto pubs = mcap::parse_qos_profiles(it->second);
  if (pubs.empty()) return q;
  q.reliable = true;
  q.transient_local = true;
  q.depth = 1;
  for (const auto& p : pubs) {
    q.reliable = q.reliable && p.reliable();
    q.transient_local = q.transient_local && p.transient_local();
    q.depth = std::max(q.depth, p.depth);
  }
  return q;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile replay", [&] {
    CLI::App app{
        "Publish an MCAP recording on the DDS domain with its recorded timing (like `ros2 bag play`).\n"
        "Payloads are sent exactly as recorded. QoS per topic comes from the recorded\n"
        "offered_qos_profiles unless --qos overrides it."};
    std::string file, qos_name, level, include_regex, exclude_regex;
    std::vector<std::string> topics, remaps;
    mcap::PlayOptions po;
    double start_offset = 0, until = 0, wait_subs = 0, delay = 0;
    bool keep_stamps = false, quiet = false;
    int domain = -1;
    app.add_option("file", file, "MCAP recording")->required()->check(CLI::ExistingFile);
    app.add_option("-r,--rate", po.rate, "playback speed factor (default 1.0)")->check(CLI::PositiveNumber);
    app.add_flag("-l,--loop", po.loop, "start again at the end, until stopped");
    app.add_option("--start-offset", start_offset, "skip this many seconds from the start of the recording")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--until", until, "stop at this many seconds from the start of the recording (0 = end)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--topics", topics, "play only these topics (ROS 2 names)");
    app.add_option("-e,--regex", include_regex, "play only topics matching this regular expression");
    app.add_option("-x,--exclude", exclude_regex, "do not play topics matching this regular expression");
    app.add_option("--remap", remaps, "rename a topic: FROM:=TO (repeatable)");
    app.add_option("--qos", qos_name, "override every topic's QoS with a preset: sensor, reliable or state");
    app.add_option("--wait-for-subscribers", wait_subs,
                   "wait up to this many seconds until every topic has a subscriber before playing");
    app.add_option("--delay", delay, "seconds to wait after creating the writers (discovery)")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--keep-timestamps", keep_stamps, "send the recorded publish time as source timestamp (default: now)");
    app.add_flag("-q,--quiet", quiet, "no progress line");
    app.add_option("--realtime", po.realtime_priority,
                   "play from a SCHED_FIFO thread of this priority (1-99, needs root or CAP_SYS_NICE): sub-ms "
                   "timing on a busy machine")
        ->check(CLI::Range(0, 99));
    app.add_option("--log-level", level, "trace, debug, info (default), warn, error, off");
    cli::add_domain_option(app, domain);
    tactile::cli::parse(app, argc, argv);
    log::init("tactile-replay", level);
    install_shutdown_handlers();

    std::optional<std::regex> inc, exc;
    try {
      if (!include_regex.empty()) inc.emplace(include_regex);
      if (!exclude_regex.empty()) exc.emplace(exclude_regex);
    } catch (const std::regex_error& e) {
      throw InvalidInput(std::string("bad regular expression: ") + e.what());
    }
    std::map<std::string, std::string> remap;
    for (const auto& r : remaps) {
      auto p = r.find(":=");
      if (p == std::string::npos || p == 0 || p + 2 == r.size()) {
        throw InvalidInput("--remap '" + r + "' is not FROM:=TO");
      }
      auto norm = [](std::string t) {
        if (t.rfind('/', 0) != 0) t.insert(t.begin(), '/');
        return t;
      };
      remap[norm(r.substr(0, p))] = norm(r.substr(p + 2));
    }
    std::optional<rawdds::Qos> qos_override;
    if (!qos_name.empty()) qos_override = rawdds::qos_from_name(qos_name);

    mcap::Reader reader(file);
    const mcap::Summary& s = reader.summary();
    rawdds::Participant participant(domain >= 0 ? std::optional<int>(domain) : std::nullopt);
    std::map<uint16_t, Out> outs;
    for (const auto& [id, c] : s.channels) {
      bool chosen = topics.empty() && !inc;
      for (const auto& t : topics)
        chosen = chosen || t == c.topic ||
                 (c.topic.size() == t.size() + 1 && c.topic[0] == '/' && c.topic.compare(1, std::string::npos, t) == 0);
      if (inc && std::regex_match(c.topic, *inc)) chosen = true;
      if (exc && std::regex_match(c.topic, *exc)) chosen = false;
      if (!chosen) continue;
      auto sc = s.schemas.find(c.schema_id);
      if (sc == s.schemas.end() || sc->second.name.empty()) {
        spdlog::warn("{}: no schema name, so no DDS type name: not played", c.topic);
        continue;
      }
      if (c.message_encoding != "cdr") {
        spdlog::warn("{}: message encoding '{}' is not cdr: not played", c.topic, c.message_encoding);
        continue;
      }
      Out o;
      o.topic = remap.count(c.topic) ? remap[c.topic] : c.topic;
      o.qos = qos_override ? *qos_override : qos_from_metadata(c);
      o.dds_topic = std::make_unique<rawdds::RawTopic>(participant, mcap::wire_topic_from_ros(o.topic),
                                                       typesys::to_dds_name(sc->second.name));
      o.writer = std::make_unique<rawdds::RawWriter>(participant, *o.dds_topic, o.qos);
      spdlog::info("{} -> {} [{}] {}", c.topic, o.topic, sc->second.name, rawdds::describe(o.qos));
      outs.emplace(id, std::move(o));
    }
    if (outs.empty()) throw InvalidInput("no topic of " + file + " selected for replay");
    for (const auto& [id, o] : outs) po.channels.insert(id);

    if (wait_subs > 0) {
      const int64_t deadline = monotonic_ns() + static_cast<int64_t>(wait_subs * 1e9);
      while (!shutdown_requested() && monotonic_ns() < deadline) {
        bool all = true;
        for (const auto& [id, o] : outs) all = all && o.writer->matched() > 0;
        if (all) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      for (const auto& [id, o] : outs) {
        if (o.writer->matched() == 0) spdlog::warn("{}: no subscriber after {} s, playing anyway", o.topic, wait_subs);
      }
    }
    if (delay > 0) wait_for_shutdown(std::chrono::milliseconds(static_cast<int64_t>(delay * 1000)));

    po.start_offset_ns = static_cast<int64_t>(start_offset * 1e9);
    if (until > 0) {
      uint64_t first = s.statistics ? s.statistics->message_start_time : 0;
      po.end_time = first + static_cast<uint64_t>(until * 1e9);
    }
    mcap::Player player(reader, po);
    std::atomic<bool> stop{false};
    std::thread watcher([&] {
      wait_for_shutdown();
      stop = true;
    });
    const bool tty = ::isatty(2);
    const double total = player.last_time() > player.first_time()
                             ? static_cast<double>(player.last_time() - player.first_time()) * 1e-9
                             : 0.0;
    int64_t last_line = 0;
    auto st = player.play(
        [&](const mcap::PlayedMessage& m) {
          Out& o = outs.at(m.channel->id);
          if (keep_stamps) {
            o.writer->write(*m.data, static_cast<int64_t>(m.publish_time));
          } else {
            o.writer->write(*m.data);
          }
          o.sent++;
        },
        stop,
        [&](uint64_t pos, uint64_t n) {
          if (quiet) return;
          int64_t now = monotonic_ns();
          if (!tty && now - last_line < 1'000'000'000) return;
          last_line = now;
          std::fprintf(stderr, "%s[replay] %8.2f / %.2f s  %" PRIu64 " msgs  x%.2f%s", tty ? "\r" : "",
                       static_cast<double>(pos) * 1e-9, total, n, po.rate, tty ? "   " : "\n");
        });
    request_shutdown();
    watcher.join();
    if (tty && !quiet) std::fprintf(stderr, "\n");
    std::printf("replayed %" PRIu64 " messages in %d pass%s; timing error p50 %.3f ms, p99 %.3f ms\n", st.messages,
                st.loops, st.loops == 1 ? "" : "es", static_cast<double>(mcap::percentile(st.lateness_ns, 50)) * 1e-6,
                static_cast<double>(mcap::percentile(st.lateness_ns, 99)) * 1e-6);
    for (const auto& [id, o] : outs) std::printf("  %s: %" PRIu64 " msgs\n", o.topic.c_str(), o.sent);
    return 0;
  });
}
