// tactile record: records DDS topics to MCAP, like `ros2 bag record`, with payloads byte for byte as received.
#include "tactile/cli/main.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>

#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/core/time.hpp"
#include "tactile/record/recorder.hpp"

namespace {

/// Large camera samples arrive in bursts of UDP fragments: with Cyclone's default socket receive buffer a
/// busy machine drops some. Ask for `bytes` (capped at net.core.rmem_max, which Cyclone cannot exceed)
/// through CYCLONEDDS_URI, before the user's own configuration so that it still has the last word.
void request_socket_buffer(uint64_t bytes) {
  if (bytes == 0) return;
  uint64_t max = 0;
  std::ifstream f("/proc/sys/net/core/rmem_max");
  f >> max;
  if (max < bytes) {
    if (max < (1u << 20)) {
      spdlog::warn(
          "net.core.rmem_max is {} bytes: large messages may be dropped (raise it, e.g. sysctl -w "
          "net.core.rmem_max=8388608)",
          max);
    }
    bytes = max;
  }
  if (bytes == 0) return;
  std::string xml = "<CycloneDDS><Domain><Internal><SocketReceiveBufferSize min=\"" + std::to_string(bytes) +
                    "B\"/></Internal></Domain></CycloneDDS>";
  const char* user = std::getenv("CYCLONEDDS_URI");
  if (user && *user) xml += std::string(",") + user;
  ::setenv("CYCLONEDDS_URI", xml.c_str(), 1);
}

/// SCHED_FIFO for this thread, and so for every thread started after it (Cyclone's receive threads, the
/// writer's compression thread): on a saturated machine they then drain the sockets before they overflow.
void request_realtime(int priority) {
  if (priority <= 0) return;
  sched_param p{};
  p.sched_priority = priority;
  int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc != 0) spdlog::warn("cannot use real-time priority {}: {}", priority, std::strerror(rc));
}

}  // namespace

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile record", [&] {
    CLI::App app{
        "Record DDS topics to an MCAP file (ros2 profile: ros2msg schemas, cdr channels with\n"
        "offered_qos_profiles, log time = receive time, publish time = source timestamp).\n"
        "Topics are discovered as they appear. Without -a, topic names or -e, every ROS 2 topic is\n"
        "recorded. Stops cleanly on SIGINT/SIGTERM; after a crash, `tactile mcap recover FILE`."};
    tactile::record::RecorderOptions o;
    std::string compression = "zstd";
    double chunk_seconds = 1.0, max_duration_s = 0, duration_s = 0, status_s = 1.0;
    bool sync_disk = false;
    uint64_t socket_buffer = 8u << 20;
    int realtime = 0;
    int domain = -1;
    std::string level;
    std::time_t now = std::time(nullptr);
    char def[64];
    std::strftime(def, sizeof def, "tactile_%Y_%m_%d-%H_%M_%S.mcap", std::localtime(&now));
    o.output = def;
    app.add_option("topics", o.selection.topics, "topics to record (ROS 2 names, e.g. /tactile/left/image_raw)");
    app.add_flag("-a,--all", o.selection.all, "record every topic");
    app.add_option("-e,--regex", o.selection.include_regex, "record topics matching this regular expression");
    app.add_option("-x,--exclude", o.selection.exclude_regex, "never record topics matching this regular expression");
    app.add_flag("--include-hidden-topics", o.selection.include_hidden, "also topics without the ROS 2 rt/ prefix");
    app.add_option("-o,--output", o.output, "output file (default tactile_<date>.mcap); split files: NAME_<i>.mcap");
    app.add_option("--compression", compression, "chunk compression: zstd (default), lz4 or none")
        ->check(CLI::IsMember({"zstd", "lz4", "none"}));
    app.add_option("--compression-level", o.writer.compression_level,
                   "zstd level (default 1) or lz4 HC level (0 = fast)");
    app.add_option("--chunk-size", o.writer.chunk_size, "uncompressed bytes per chunk (default 1048576)")
        ->check(CLI::Range(uint64_t{4096}, uint64_t{1} << 30));
    app.add_option("--chunk-max-duration", chunk_seconds,
                   "close a chunk after this many seconds at most (default 1): a crash loses no more")
        ->check(CLI::Range(0.01, 60.0));
    app.add_flag("--sync-disk", sync_disk, "fdatasync every chunk (survives power loss; slower)");
    app.add_option("-b,--max-bag-size", o.split.max_bytes, "start a new file after this many bytes (0 = never)");
    app.add_option("-d,--max-bag-duration", max_duration_s, "start a new file after this many seconds (0 = never)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--duration", duration_s, "stop after this many seconds (0 = until SIGINT/SIGTERM)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--status-period", status_s, "seconds between status lines on stderr (0 = none)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--socket-buffer", socket_buffer,
                   "UDP receive buffer to ask Cyclone for, bytes (default 8 MiB, capped at net.core.rmem_max; 0 = "
                   "Cyclone's default)");
    app.add_option("--realtime", realtime,
                   "run the receive and writer threads SCHED_FIFO at this priority (1-99, root or CAP_SYS_NICE)")
        ->check(CLI::Range(0, 99));
    app.add_option("--log-level", level, "trace, debug, info (default), warn, error, off");
    tactile::cli::add_domain_option(app, domain);
    tactile::cli::parse(app, argc, argv);

    tactile::log::init("tactile-record", level);
    o.writer.compression = tactile::mcap::compression_from_name(compression);
    o.writer.chunk_max_duration_ns = static_cast<int64_t>(chunk_seconds * 1e9);
    o.writer.sync = sync_disk ? tactile::mcap::SyncMode::Disk : tactile::mcap::SyncMode::Kernel;
    o.writer.library = "tactile-record 0.1";
    o.split.max_duration_ns = static_cast<int64_t>(max_duration_s * 1e9);
    tactile::install_shutdown_handlers();
    request_socket_buffer(socket_buffer);
    request_realtime(realtime);

    auto bus = tactile::record::make_cyclone_bus(domain >= 0 ? std::optional<int>(domain) : std::nullopt);
    tactile::record::Recorder rec(*bus, o);
    const int64_t start = tactile::monotonic_ns();
    int64_t last_status = start;
    uint64_t last_bytes = 0;
    const bool tty = ::isatty(2);
    while (!tactile::shutdown_requested()) {
      rec.poll(std::chrono::milliseconds(100));
      int64_t now_ns = tactile::monotonic_ns();
      if (duration_s > 0 && now_ns - start >= static_cast<int64_t>(duration_s * 1e9)) break;
      if (status_s > 0 && now_ns - last_status >= static_cast<int64_t>(status_s * 1e9)) {
        auto ws = rec.writer_stats();
        double dt = static_cast<double>(now_ns - last_status) * 1e-9;
        std::fprintf(stderr, "%s[record] %.1f s  %zu topics  %" PRIu64 " msgs  %.1f MB/s in  %.1f MB written%s",
                     tty ? "\r" : "", static_cast<double>(now_ns - start) * 1e-9, rec.topics().size(), rec.messages(),
                     static_cast<double>(rec.bytes() - last_bytes) / dt / 1e6, static_cast<double>(ws.file_bytes) / 1e6,
                     tty ? "   " : "\n");
        last_bytes = rec.bytes();
        last_status = now_ns;
      }
    }
    rec.stop();
    if (tty && status_s > 0) std::fprintf(stderr, "\n");
    auto ws = rec.writer_stats();
    std::printf("recorded %" PRIu64 " messages (%.1f MB) on %zu topics into", rec.messages(),
                static_cast<double>(rec.bytes()) / 1e6, rec.topics().size());
    for (const auto& f : rec.files()) std::printf(" %s", f.c_str());
    std::printf("\n");
    for (const auto& t : rec.topics()) {
      std::printf("  %s [%s] %" PRIu64 " msgs%s\n", t.topic.c_str(), t.type.c_str(), t.messages,
                  t.has_schema ? "" : " (no schema)");
    }
    std::printf("  chunks %" PRIu64 ", %.1f MB -> %.1f MB\n", ws.chunks,
                static_cast<double>(ws.uncompressed_bytes) / 1e6, static_cast<double>(ws.compressed_bytes) / 1e6);
    return 0;
  });
}
