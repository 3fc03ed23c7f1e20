// Replay timing benchmark (run by hand, inside tests/tools/isolated): a recording of N simulated
// 640x480 mono8 cameras at 30 Hz is written with tactile::mcap, then played by tactile::mcap::Player into
// Cyclone DDS raw writers (as tactile-replay does) with a subscriber in the same process. Prints the timing
// error (publish moment minus the moment the recorded timing asks for) p50 / p99 / max, and what arrived.
//
//   tests/tools/isolated bench build/bin/tactile-bench-mcap-replay [--streams 8] [--seconds 10]
#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "tactile/core/time.hpp"
#include "tactile/mcap/player.hpp"
#include "tactile/mcap/writer.hpp"
#include "tactile/rawdds/rawdds.hpp"
#include "tactile/sim/simulator.hpp"

using namespace tactile;

int main(int argc, char** argv) {
  CLI::App app{"tactile replay timing benchmark"};
  int streams = 8;
  double seconds = 10, rate = 1.0;
  bool subscribe = true;
  int realtime = 0;
  std::string file = "/tmp/tactile-bench-replay.mcap";
  app.add_option("--streams", streams, "camera streams (default 8)");
  app.add_option("--seconds", seconds, "length of the recording (default 10)");
  app.add_option("--rate", rate, "playback rate (default 1)");
  app.add_option("--file", file, "recording to write and play");
  app.add_option("--realtime", realtime, "SCHED_FIFO priority of the playing thread (0 = normal scheduling)");
  app.add_flag("!--no-subscriber", subscribe, "no subscriber (publish into the void)");
  CLI11_PARSE(app, argc, argv);

  // A recording at exact 30 Hz per stream, streams offset by 1/240 s (as 8 free-running cameras would be).
  {
    sim::SimConfig cfg;
    cfg.render.encoding = sim::Encoding::Mono8;
    sim::Simulator sim(cfg);
    sim.reset(3);
    std::vector<cv::Mat> frames;
    for (int f = 0; f < 10; ++f) frames.push_back(sim.step(sim::ContactState{}).image.clone());
    mcap::Writer w(file);
    uint16_t sc = w.add_schema("sensor_msgs/msg/Image", "ros2msg", "");
    std::vector<uint16_t> ch;
    for (int s = 0; s < streams; ++s) {
      ch.push_back(w.add_channel(sc, std::string("/bench/cam").append(std::to_string(s)).append("/image_raw"), "cdr"));
    }
    const uint64_t t0 = 1'800'000'000'000'000'000ull;
    const int64_t n = static_cast<int64_t>(seconds * 30);
    std::vector<uint8_t> payload(4 + 640 * 480 + 64, 0);
    payload[1] = 1;
    for (int64_t i = 0; i < n; ++i) {
      for (int s = 0; s < streams; ++s) {
        uint64_t t = t0 + static_cast<uint64_t>(i) * 33'333'333ull + static_cast<uint64_t>(s) * 4'166'666ull;
        const cv::Mat& img = frames[static_cast<size_t>(i % 10)];
        std::copy(img.data, img.data + img.total(), payload.begin() + 64);
        w.write(ch[static_cast<size_t>(s)], t, t, payload.data(), payload.size());
      }
    }
  }

  rawdds::Participant pub, sub;
  mcap::Reader reader(file);
  const auto& summary = reader.summary();
  std::map<uint16_t, std::unique_ptr<rawdds::RawWriter>> writers;
  std::vector<std::unique_ptr<rawdds::RawTopic>> topics;
  std::vector<std::unique_ptr<rawdds::RawReader>> readers;
  for (const auto& [id, c] : summary.channels) {
    std::string wire = std::string("rt").append(c.topic);
    topics.push_back(std::make_unique<rawdds::RawTopic>(pub, wire, "sensor_msgs::msg::dds_::Image_"));
    writers[id] = std::make_unique<rawdds::RawWriter>(pub, *topics.back(), rawdds::qos_from_name("sensor"));
    if (subscribe) {
      topics.push_back(std::make_unique<rawdds::RawTopic>(sub, wire, "sensor_msgs::msg::dds_::Image_"));
      readers.push_back(std::make_unique<rawdds::RawReader>(sub, *topics.back(), rawdds::Qos{false, false, 64}));
    }
  }
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> received{0};
  std::vector<std::thread> takers;
  for (auto& r : readers) {
    takers.emplace_back([&, rr = r.get()] {
      while (!stop.load()) received += rr->take(std::chrono::milliseconds(50)).size();
    });
  }
  for (auto& [id, w] : writers) {
    while (subscribe && w->matched() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  mcap::PlayOptions po;
  po.rate = rate;
  po.realtime_priority = realtime;
  mcap::Player player(reader, po);
  std::atomic<bool> never{false};
  auto st = player.play([&](const mcap::PlayedMessage& m) { writers.at(m.channel->id)->write(*m.data); }, never);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  stop = true;
  for (auto& t : takers) t.join();
  std::printf("replayed %llu messages of %d x 640x480 mono8 @ 30 Hz (%.1f s, rate %.1f, %s)\n",
              static_cast<unsigned long long>(st.messages), streams, st.duration_s, rate,
              realtime > 0 ? ("SCHED_FIFO " + std::to_string(realtime)).c_str() : "normal scheduling");
  std::printf("timing error     p50 %.3f ms  p99 %.3f ms  max %.3f ms\n",
              static_cast<double>(mcap::percentile(st.lateness_ns, 50)) * 1e-6,
              static_cast<double>(mcap::percentile(st.lateness_ns, 99)) * 1e-6,
              static_cast<double>(mcap::percentile(st.lateness_ns, 100)) * 1e-6);
  if (subscribe) {
    std::printf("received         %llu of %llu\n", static_cast<unsigned long long>(received.load()),
                static_cast<unsigned long long>(st.messages));
  }
  std::filesystem::remove(file);
  return 0;
}
