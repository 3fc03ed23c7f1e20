// image-stream: camera-sized image streams through the project's DDS layer, counted per frame (docs/dds.md,
// "Image loss"; used by the test dds_sensor_images_delivered and by tests/bench/dds/image_loss.sh).
//
//   image-stream pub --sensors left,right --count 60 --rate 30 --readers 2 [--after FILE...]
//       one writer per sensor with the camera's writer QoS (sensor preset, writer_qos()) on one participant
//       whose shared-memory segment is sized as tactile-camera sizes it (--shm-segment auto; "default" is Fast
//       DDS's 512 KB), each on its own thread at --rate Hz, all on the same tick like the camera service; frame i
//       carries i in its first four data bytes. Waits until every writer has --readers matched readers and
//       the --after files exist, then publishes --count frames per sensor and prints "published=N".
//   image-stream sub --vendor fastdds|cyclone --sensors left,right --count 60 --work-ms 3 [--ready FILE]
//       fastdds: one tactile::dds::Subscriber per sensor in one participant, like tactile-displacement
//       (--delivery thread, its callbacks on their own threads; listener: on Fast DDS's receive thread);
//       cyclone: one tactile::rawdds::RawReader per sensor, like tactile hz. Each frame costs --work-ms of CPU
//       (the tracker's work). Prints "<vendor> <sensor> received=R of N (P %) ..." per sensor (fastdds also the
//       readers' SAMPLE_LOST / SAMPLE_REJECTED counts); exit code 0 if every sensor got >= --min-percent.
// Counting is by frame index, never by time: a frame either arrived or it did not. --one-thread and --phase-ms
// exist for the experiments in docs/dds.md.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "tactile/core/log.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/rawdds/rawdds.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace td = tactile::dds;

struct Tally {
  std::string sensor;
  std::mutex mutex;
  std::vector<bool> seen;
  int received = 0;
  int duplicates = 0;
  int out_of_range = 0;
  Clock::time_point last{};

  void add(int64_t index) {
    std::lock_guard<std::mutex> lock(mutex);
    last = Clock::now();
    if (index < 0 || index >= static_cast<int64_t>(seen.size())) {
      ++out_of_range;
      return;
    }
    if (seen[static_cast<size_t>(index)]) {
      ++duplicates;
      return;
    }
    seen[static_cast<size_t>(index)] = true;
    ++received;
  }
};

int64_t index_of(const std::vector<uint8_t>& data) {
  if (data.size() < 4) return -1;
  uint32_t v = 0;
  std::memcpy(&v, data.data(), 4);
  return static_cast<int64_t>(v);
}

void spend_cpu(double ms) {
  if (ms <= 0) return;
  const auto end = Clock::now() + std::chrono::microseconds(static_cast<int64_t>(ms * 1000));
  volatile uint64_t x = 0;
  while (Clock::now() < end) {
    for (int i = 0; i < 1000; ++i) x = x + static_cast<uint64_t>(i);
  }
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = s.find(',', start);
    const std::string part = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!part.empty()) out.push_back(part);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

int run_pub(const std::vector<std::string>& sensors, int count, double rate, int readers, double wait_s, int width,
            int height, double linger_s, double phase_ms, bool one_thread, const std::string& segment,
            const std::vector<std::string>& after) {
  td::ParticipantOptions po{.name = "image-stream-pub"};
  if (segment == "auto") {  // as tactile-camera sizes it
    po.shm_segment_bytes = td::shm_segment_for(sensors.size() * (static_cast<uint64_t>(width) * height * 3 + 4096),
                                               td::qos(td::QosPreset::Sensor).depth);
  } else if (segment != "default") {
    po.shm_segment_bytes = static_cast<uint32_t>(std::stoul(segment));
  }
  td::Participant p(po);
  std::vector<std::unique_ptr<td::Publisher<sensor_msgs::msg::Image>>> pubs;
  for (const auto& s : sensors) {
    pubs.push_back(std::make_unique<td::Publisher<sensor_msgs::msg::Image>>(p, td::sensor_topic(s, "image_raw"),
                                                                            td::qos(td::QosPreset::Sensor)));
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000));
  for (;;) {
    bool all = true;
    for (auto& pub : pubs) all = all && pub->matched() >= readers;
    for (const auto& f : after) all = all && std::filesystem::exists(f);
    if (all) break;
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "image-stream pub: fewer than %d readers matched (or --after files) within %.0f s\n",
                   readers, wait_s);
      return 2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Matching is seen by the writer first; give the readers' side a moment to finish it too.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::vector<std::thread> threads;
  std::atomic<int> published{0};
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate));
  const auto start = Clock::now();
  auto stream = [&](size_t k, size_t n) {  // sensors k .. k+n-1, in turn on each tick
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(40, 80, 120));
    auto next = start + std::chrono::microseconds(static_cast<int64_t>(k * phase_ms * 1000));
    for (int i = 0; i < count; ++i) {
      std::this_thread::sleep_until(next);
      next += period;
      const uint32_t v = static_cast<uint32_t>(i);
      std::memcpy(img.data, &v, 4);
      for (size_t j = k; j < k + n; ++j) {
        if (pubs[j]->publish(td::to_msg(img, tactile::now_stamp(), sensors[j] + "_optical"))) ++published;
      }
    }
  };
  if (one_thread) {
    threads.emplace_back(stream, 0, pubs.size());
  } else {
    for (size_t k = 0; k < pubs.size(); ++k) threads.emplace_back(stream, k, 1);
  }
  for (auto& t : threads) t.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(linger_s * 1000)));
  std::printf("published=%d\n", published.load());
  return 0;
}

int report(const char* vendor, std::vector<std::unique_ptr<Tally>>& tallies, int count, double min_percent) {
  bool ok = true;
  for (auto& t : tallies) {
    std::lock_guard<std::mutex> lock(t->mutex);
    std::string missing;
    int shown = 0;
    for (int i = 0; i < count && shown < 8; ++i) {
      if (!t->seen[static_cast<size_t>(i)]) {
        missing += (missing.empty() ? "" : ",") + std::to_string(i);
        ++shown;
      }
    }
    const double pct = 100.0 * t->received / count;
    std::printf("%s %s received=%d of %d (%.1f %%) duplicates=%d first_missing=%s\n", vendor, t->sensor.c_str(),
                t->received, count, pct, t->duplicates, missing.empty() ? "-" : missing.c_str());
    ok = ok && pct >= min_percent;
  }
  std::fflush(stdout);
  return ok ? 0 : 1;
}

/// --ready FILE: created once every reader of this process has matched its writer.
std::string g_ready_file;
template <class Readers>
void announce_ready(const Readers& readers, double timeout_s) {
  if (g_ready_file.empty()) return;
  const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  for (;;) {
    bool all = true;
    for (const auto& r : readers) all = all && r->matched() > 0;
    if (all || Clock::now() > end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::ofstream(g_ready_file) << "ready\n";
}

/// Waits until every sensor has all count frames, or none came for idle_s after the first, or timeout_s.
void wait_done(std::vector<std::unique_ptr<Tally>>& tallies, int count, double idle_s, double timeout_s) {
  const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (Clock::now() < end) {
    bool all = true, idle = true, any = false;
    for (auto& t : tallies) {
      std::lock_guard<std::mutex> lock(t->mutex);
      all = all && t->received >= count;
      if (t->last != Clock::time_point{}) {
        any = true;
        idle = idle && Clock::now() - t->last > std::chrono::milliseconds(static_cast<int64_t>(idle_s * 1000));
      }
    }
    if (all || (any && idle)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int run_fastdds_sub(std::vector<std::unique_ptr<Tally>>& tallies, int count, double work_ms, double idle_s,
                    double timeout_s, double min_percent, td::Delivery delivery) {
  td::Participant p({.name = "image-stream-sub"});
  std::vector<std::unique_ptr<td::Subscriber<sensor_msgs::msg::Image>>> subs;
  for (auto& t : tallies) {
    Tally* tp = t.get();
    subs.push_back(std::make_unique<td::Subscriber<sensor_msgs::msg::Image>>(
        p, td::sensor_topic(t->sensor, "image_raw"), td::qos(td::QosPreset::Sensor),
        [tp, work_ms](const sensor_msgs::msg::Image& m, const td::ReceiveInfo&) {
          tp->add(index_of(m.data()));
          spend_cpu(work_ms);
        },
        delivery));
  }
  announce_ready(subs, timeout_s);
  wait_done(tallies, count, idle_s, timeout_s);
  int rc = report("fastdds", tallies, count, min_percent);
  for (size_t k = 0; k < subs.size(); ++k) {
    eprosima::fastdds::dds::SampleLostStatus lost;
    eprosima::fastdds::dds::SampleRejectedStatus rejected;
    subs[k]->reader()->get_sample_lost_status(lost);
    subs[k]->reader()->get_sample_rejected_status(rejected);
    std::printf("fastdds %s middleware: sample_lost=%d sample_rejected=%d (last reason %d)\n",
                tallies[k]->sensor.c_str(), lost.total_count, rejected.total_count,
                static_cast<int>(rejected.last_reason));
  }
  subs.clear();
  return rc;
}

int run_cyclone_sub(std::vector<std::unique_ptr<Tally>>& tallies, int count, double work_ms, double idle_s,
                    double timeout_s, double min_percent) {
  tactile::rawdds::Participant p;
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<tactile::rawdds::RawTopic>> topics;
  std::vector<std::unique_ptr<tactile::rawdds::RawReader>> readers;
  for (auto& t : tallies) {
    topics.push_back(std::make_unique<tactile::rawdds::RawTopic>(
        p, td::ros_topic(td::sensor_topic(t->sensor, "image_raw")), "sensor_msgs::msg::dds_::Image_"));
    readers.push_back(
        std::make_unique<tactile::rawdds::RawReader>(p, *topics.back(), tactile::rawdds::Qos{false, false, 5}));
  }
  announce_ready(readers, timeout_s);
  for (size_t k = 0; k < tallies.size(); ++k) {
    threads.emplace_back([&, k] {
      sensor_msgs::msg::ImagePubSubType type;
      sensor_msgs::msg::Image img;
      while (!stop.load()) {
        for (auto& s : readers[k]->take(std::chrono::milliseconds(50))) {
          eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(s.payload.size()));
          std::memcpy(payload.data, s.payload.data(), s.payload.size());
          payload.length = static_cast<uint32_t>(s.payload.size());
          tallies[k]->add(type.deserialize(&payload, &img) ? index_of(img.data()) : -1);
          spend_cpu(work_ms);
        }
      }
    });
  }
  wait_done(tallies, count, idle_s, timeout_s);
  stop = true;
  for (auto& t : threads) t.join();
  return report("cyclone", tallies, count, min_percent);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Camera-sized image streams through the project's DDS layer, counted per frame"};
  app.require_subcommand(1);
  std::string sensors_arg = "left,right", vendor = "fastdds", segment = "auto", delivery = "thread";
  int count = 60, readers = 1, width = 640, height = 480;
  bool one_thread = false;
  std::vector<std::string> after;
  double phase_ms = 0, rate = 30, wait_s = 20, linger_s = 1, work_ms = 3, idle_s = 3, timeout_s = 60, min_percent = 95;
  auto* pub = app.add_subcommand("pub", "publish --count frames per sensor at --rate Hz");
  auto* sub = app.add_subcommand("sub", "count the frames received per sensor");
  for (auto* c : {pub, sub}) {
    c->add_option("--sensors", sensors_arg, "comma-separated sensor names")->capture_default_str();
    c->add_option("--count", count, "frames per sensor")->capture_default_str()->check(CLI::Range(1, 1000000));
  }
  pub->add_option("--rate", rate, "frames per second per sensor")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  pub->add_option("--readers", readers, "matched readers to wait for on every writer")->capture_default_str();
  pub->add_option("--wait", wait_s, "seconds to wait for them")->capture_default_str();
  pub->add_option("--after", after, "files to wait for too (the readers' --ready files)");
  sub->add_option("--ready", g_ready_file, "file to create once every reader has matched its writer");
  pub->add_option("--width", width)->capture_default_str();
  pub->add_option("--height", height)->capture_default_str();
  pub->add_option("--linger", linger_s, "seconds to stay after the last frame")->capture_default_str();
  pub->add_option("--phase-ms", phase_ms, "sensor k starts k x this later (0: all on the same tick, as the camera)")
      ->capture_default_str();
  pub->add_flag("--one-thread", one_thread, "write every sensor's frame from one thread, in turn (experiments)");
  pub->add_option("--shm-segment", segment,
                  "shared-memory segment: auto (sized as tactile-camera does), "
                  "default (Fast DDS's 512 KB) or bytes")
      ->capture_default_str();
  sub->add_option("--vendor", vendor, "fastdds (tactile::dds) or cyclone (tactile::rawdds)")
      ->check(CLI::IsMember({"fastdds", "cyclone"}))
      ->capture_default_str();
  sub->add_option("--delivery", delivery,
                  "fastdds: callbacks on the subscriber's own thread (thread, as "
                  "tactile-displacement) or on Fast DDS's receive thread (listener)")
      ->check(CLI::IsMember({"thread", "listener"}))
      ->capture_default_str();
  sub->add_option("--work-ms", work_ms, "CPU time spent per frame in the callback")->capture_default_str();
  sub->add_option("--idle", idle_s, "end this long after the last frame")->capture_default_str();
  sub->add_option("--timeout", timeout_s, "end at the latest after this long")->capture_default_str();
  sub->add_option("--min-percent", min_percent, "exit 0 only if every sensor got this share")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  tactile::log::init("image-stream");
  const auto sensors = split(sensors_arg);
  if (sensors.empty()) {
    std::fprintf(stderr, "image-stream: no sensors\n");
    return 2;
  }
  if (pub->parsed())
    return run_pub(sensors, count, rate, readers, wait_s, width, height, linger_s, phase_ms, one_thread, segment,
                   after);
  std::vector<std::unique_ptr<Tally>> tallies;
  for (const auto& s : sensors) {
    tallies.push_back(std::make_unique<Tally>());
    tallies.back()->sensor = s;
    tallies.back()->seen.assign(static_cast<size_t>(count), false);
  }
  return vendor == "fastdds" ? run_fastdds_sub(tallies, count, work_ms, idle_s, timeout_s, min_percent,
                                               delivery == "thread" ? td::Delivery::OwnThread : td::Delivery::Listener)
                             : run_cyclone_sub(tallies, count, work_ms, idle_s, timeout_s, min_percent);
}
