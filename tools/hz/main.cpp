// tactile hz TOPIC: rate, period jitter and bandwidth of a topic, like `ros2 topic hz` and `ros2 topic bw`.
#include <cmath>
#include <cstdio>
#include <deque>

#include "tactile/cli/main.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/core/time.hpp"
#include "tactile/rawdds/subscribe.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile hz", [&] {
    CLI::App app{"Measure the rate of a topic from the arrival times of its messages: average rate, min/max period,\n"
                 "standard deviation of the period (jitter) and bandwidth over a sliding window, once a second."};
    std::string topic;
    int domain = -1, window = 100, reports = 0;
    double wait_s = 10, duration = 0;
    bool source = false;
    app.add_option("topic", topic, "topic name, e.g. tactile/left/image_raw")->required();
    tactile::cli::add_domain_option(app, domain);
    app.add_option("--window", window, "messages in the sliding window (default 100)")->check(CLI::Range(2, 100000));
    app.add_option("-n,--reports", reports, "exit after this many reports")->check(CLI::PositiveNumber);
    app.add_option("-d,--duration", duration, "exit after this many seconds")->check(CLI::NonNegativeNumber);
    app.add_flag("--source-time", source, "use the publishers' source timestamps instead of arrival times");
    app.add_option("-w,--wait", wait_s, "seconds to wait for a publisher to appear (default 10)")->check(CLI::NonNegativeNumber);
    tactile::cli::parse(app, argc, argv);

    tactile::install_shutdown_handlers();
    tactile::rawdds::Participant p(domain >= 0 ? std::optional<int>(domain) : std::nullopt);
    auto sub = tactile::rawdds::subscribe_discovered(p, topic, std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000)));
    std::deque<std::pair<int64_t, size_t>> samples;  // time ns, bytes
    const int64_t start = tactile::monotonic_ns();
    int64_t next_report = start + 1'000'000'000;
    int done = 0;
    uint64_t total = 0;
    while (!tactile::shutdown_requested()) {
      for (auto& s : sub.reader->take(std::chrono::milliseconds(50))) {
        samples.emplace_back(source ? s.source_timestamp_ns : s.reception_timestamp_ns, s.payload.size());
        if (samples.size() > static_cast<size_t>(window)) samples.pop_front();
        ++total;
      }
      const int64_t now = tactile::monotonic_ns();
      if (duration > 0 && now - start >= static_cast<int64_t>(duration * 1e9)) break;
      if (now < next_report) continue;
      next_report += 1'000'000'000;
      if (samples.size() < 2) {
        std::printf("no new messages\n");
      } else {
        double sum = 0, sum2 = 0, mn = 1e18, mx = 0, bytes = 0;
        for (size_t i = 1; i < samples.size(); ++i) {
          const double dt = static_cast<double>(samples[i].first - samples[i - 1].first) * 1e-9;
          sum += dt;
          sum2 += dt * dt;
          mn = std::min(mn, dt);
          mx = std::max(mx, dt);
        }
        for (auto& [t, b] : samples) bytes += static_cast<double>(b);
        const double n = static_cast<double>(samples.size() - 1);
        const double mean = sum / n;
        const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
        std::printf("average rate: %.3f\n\tmin: %.4fs max: %.4fs std dev: %.5fs window: %zu\n\tbandwidth: %.1f KiB/s, %.1f KiB per message\n",
                    mean > 0 ? 1.0 / mean : 0.0, mn, mx, sd, samples.size(), mean > 0 ? bytes / samples.size() / mean / 1024.0 : 0.0,
                    bytes / samples.size() / 1024.0);
      }
      std::fflush(stdout);
      if (reports > 0 && ++done >= reports) break;
    }
    std::fprintf(stderr, "%llu messages received\n", static_cast<unsigned long long>(total));
    return 0;
  });
}
