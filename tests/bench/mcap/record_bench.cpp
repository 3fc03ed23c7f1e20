// Recorder benchmark (run by hand, inside tests/tools/isolated): N simulated FingerVision cameras
// (640x480 mono8, the simulator's typical rendering) published at 30 Hz each through Cyclone DDS
// to a real tactile-record process writing zstd. Prints the recorder's CPU use, the input and write rates,
// and the number of messages published but not recorded.
//
//   tests/tools/isolated bench build/bin/tactile-bench-mcap-record [--streams 8] [--seconds 10]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "tactile/core/time.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/rawdds/rawdds.hpp"
#include "tactile/sim/simulator.hpp"

using namespace tactile;

namespace {

std::vector<uint8_t> image_cdr(const cv::Mat& img, int64_t stamp_ns, const std::string& frame) {
  std::vector<uint8_t> b = {0x00, 0x01, 0x00, 0x00};
  auto align = [&](size_t n) {
    while ((b.size() - 4) % n) b.push_back(0);
  };
  auto u32 = [&](uint32_t v) {
    align(4);
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  auto str = [&](const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  };
  u32(static_cast<uint32_t>(stamp_ns / 1'000'000'000));
  u32(static_cast<uint32_t>(stamp_ns % 1'000'000'000));
  str(frame);
  u32(static_cast<uint32_t>(img.rows));
  u32(static_cast<uint32_t>(img.cols));
  str("mono8");
  b.push_back(0);
  u32(static_cast<uint32_t>(img.cols));
  u32(static_cast<uint32_t>(img.total()));
  b.insert(b.end(), img.data, img.data + img.total());
  return b;
}

int64_t now_ns_for_bench() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// utime + stime of a process, seconds.
double cpu_seconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto p = s.rfind(')');
  std::istringstream in(s.substr(p + 2));
  std::string field;
  unsigned long long ut = 0, st = 0;
  for (int i = 3; i <= 15; ++i) {
    in >> field;
    if (i == 14) ut = std::stoull(field);
    if (i == 15) st = std::stoull(field);
  }
  return static_cast<double>(ut + st) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tactile-record benchmark: simulated 640x480 mono8 cameras at 30 Hz, recorded with zstd"};
  int streams = 8, frames_per_stream = 30, level = 1;
  double seconds = 10;
  std::string compression = "zstd", qos = "sensor", out = "/tmp/tactile-bench-record.mcap", realtime = "0";
  app.add_option("--streams", streams, "camera streams (default 8)");
  app.add_option("--seconds", seconds, "publishing time (default 10)");
  app.add_option("--compression", compression, "zstd (default), lz4 or none");
  app.add_option("--level", level, "compression level (default 1)");
  app.add_option("--qos", qos, "publisher QoS preset: sensor (default, as the camera) or reliable");
  app.add_option("--frames", frames_per_stream, "distinct rendered frames per stream, cycled (default 30)");
  app.add_option("-o,--output", out, "recording file");
  app.add_option("--realtime", realtime, "tactile-record --realtime priority (0 = normal scheduling)");
  CLI11_PARSE(app, argc, argv);

  std::fprintf(stderr, "rendering %d x %d frames...\n", streams, frames_per_stream);
  std::vector<std::vector<cv::Mat>> frames(static_cast<size_t>(streams));
  for (int s = 0; s < streams; ++s) {
    sim::SimConfig cfg;
    cfg.render.encoding = sim::Encoding::Mono8;
    cfg.seed = static_cast<uint64_t>(100 + s);
    sim::Simulator sim(cfg);
    sim.reset(static_cast<uint64_t>(s + 1));
    sim::ContactState cs;
    for (int f = 0; f < frames_per_stream; ++f) {
      cs.in_contact = f > 5;
      cs.normal_force_n = cs.in_contact ? 2.0f + 0.2f * static_cast<float>(f) : 0.f;
      frames[static_cast<size_t>(s)].push_back(sim.step(cs).image.clone());
    }
  }

  std::string bin_dir = std::filesystem::path(argv[0]).parent_path().string();
  std::filesystem::remove(out);
  std::string level_s = std::to_string(level);
  pid_t rec = ::fork();
  if (rec == 0) {
    ::execl((bin_dir + "/tactile-record").c_str(), "tactile-record", "-o", out.c_str(), "--compression",
            compression.c_str(), "--compression-level", level_s.c_str(), "--status-period", "0", "--log-level", "warn",
            "-e", "/bench/.*", "--realtime", realtime.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  rawdds::Participant p;
  std::vector<std::unique_ptr<rawdds::RawTopic>> topics;
  std::vector<std::unique_ptr<rawdds::RawWriter>> writers;
  for (int s = 0; s < streams; ++s) {
    topics.push_back(std::make_unique<rawdds::RawTopic>(
        p, std::string("rt/bench/cam").append(std::to_string(s)).append("/image_raw"),
        "sensor_msgs::msg::dds_::Image_"));
    writers.push_back(std::make_unique<rawdds::RawWriter>(p, *topics.back(), rawdds::qos_from_name(qos)));
  }
  for (auto& w : writers) {
    auto deadline = monotonic_ns() + 20'000'000'000;
    while (w->matched() == 0 && monotonic_ns() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (w->matched() == 0) {
      std::fprintf(stderr, "the recorder did not subscribe\n");
      ::kill(rec, SIGKILL);
      return 1;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  // Publish round-robin at 30 Hz per stream.
  const int64_t period = 1'000'000'000 / 30;
  const int64_t rounds = static_cast<int64_t>(seconds * 30);
  uint64_t published = 0, bytes = 0;
  int64_t late_max = 0;
  double cpu0 = cpu_seconds(rec);
  int64_t t0 = monotonic_ns();
  for (int64_t r = 0; r < rounds; ++r) {
    int64_t due = t0 + r * period;
    while (monotonic_ns() < due) std::this_thread::sleep_for(std::chrono::microseconds(200));
    late_max = std::max(late_max, monotonic_ns() - due);
    for (int s = 0; s < streams; ++s) {
      const auto& img = frames[static_cast<size_t>(s)][static_cast<size_t>(r % frames_per_stream)];
      auto payload = image_cdr(img, now_ns_for_bench(), std::string("cam").append(std::to_string(s)));
      writers[static_cast<size_t>(s)]->write(payload);
      published++;
      bytes += payload.size();
    }
  }
  int64_t t1 = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // let the recorder drain
  double cpu1 = cpu_seconds(rec);
  int64_t t2 = monotonic_ns();
  ::kill(rec, SIGINT);
  int status = 0;
  ::waitpid(rec, &status, 0);

  mcap::Reader reader(out);
  const auto& summary = reader.summary();
  uint64_t recorded = summary.statistics ? summary.statistics->message_count : 0;
  uint64_t uncompressed = 0, compressed = 0;
  for (const auto& ci : summary.chunk_indexes) {
    uncompressed += ci.uncompressed_size;
    compressed += ci.compressed_size;
  }
  double wall = static_cast<double>(t1 - t0) * 1e-9;
  double cpu_wall = static_cast<double>(t2 - t0) * 1e-9;
  std::printf("streams %d x 640x480 mono8 @ 30 Hz, %.1f s, QoS %s, %s level %d, recorder realtime %s\n", streams, wall,
              qos.c_str(), compression.c_str(), level, realtime.c_str());
  std::printf("published        %llu messages, %.1f MB/s payload (publisher worst lateness %.1f ms)\n",
              static_cast<unsigned long long>(published), static_cast<double>(bytes) / wall / 1e6,
              static_cast<double>(late_max) * 1e-6);
  std::printf("recorded         %llu messages, dropped %lld\n", static_cast<unsigned long long>(recorded),
              static_cast<long long>(published) - static_cast<long long>(recorded));
  std::printf("recorder CPU     %.2f s over %.1f s = %.0f %% of one core\n", cpu1 - cpu0, cpu_wall,
              100.0 * (cpu1 - cpu0) / cpu_wall);
  std::printf("file             %.1f MB (%.1f %% of %.1f MB uncompressed), write rate %.1f MB/s\n",
              static_cast<double>(reader.file_size()) / 1e6,
              uncompressed ? 100.0 * static_cast<double>(compressed) / static_cast<double>(uncompressed) : 0.0,
              static_cast<double>(uncompressed) / 1e6, static_cast<double>(reader.file_size()) / wall / 1e6);
  std::printf("chunks           %zu\n", summary.chunk_indexes.size());
  return recorded == published ? 0 : 1;
}
