// tactile-record and tactile-replay as real processes on an isolated DDS domain: what is published is
// recorded byte for byte (with ros2msg schemas, QoS metadata and source timestamps), read back by the npm
// readers, replayed byte for byte; a recorder killed with SIGKILL leaves a file `tactile-mcap recover`
// completes, losing at most the last second.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cdr.hpp"
#include "tactile/core/time.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/mcap/recover.hpp"
#include "tactile/mcap/ros2.hpp"
#include "tactile/rawdds/rawdds.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile/typesys/schema.hpp"

using namespace tactile;
using namespace std::chrono_literals;

namespace {

std::string bin(const std::string& name) { return std::string(std::getenv("TACTILE_BIN_DIR")) + "/" + name; }

std::string tmp(const std::string& name) {
  std::filesystem::path d = std::getenv("TACTILE_TEST_TMP") ? std::getenv("TACTILE_TEST_TMP") : "/tmp/tactile-it-mcap";
  std::filesystem::create_directories(d);
  return (d / name).string();
}

pid_t spawn(const std::vector<std::string>& args) {
  pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid, std::chrono::seconds timeout) {
  auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(20ms);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

int run(const std::vector<std::string>& args, std::chrono::seconds timeout = 30s) {
  return wait_exit(spawn(args), timeout);
}

bool wait_matched(const rawdds::RawWriter& w, std::chrono::seconds timeout) {
  auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (w.matched() > 0) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

int64_t system_ns_for_test() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Published {
  std::vector<uint8_t> payload;
  int64_t source_ns;
};

std::vector<uint8_t> image(int i) {
  std::vector<uint8_t> px(64 * 48);
  for (size_t k = 0; k < px.size(); ++k) px[k] = static_cast<uint8_t>((k * 13 + static_cast<size_t>(i) * 5) & 0xff);
  return mcap::test::image_cdr(1000 + i, static_cast<uint32_t>(i) * 1000, "left_optical", 48, 64, "mono8", px);
}

}  // namespace

TEST(McapRecordReplay, RecordsByteExactAndReplaysByteExact) {
  const std::string file = tmp("session.mcap");
  std::filesystem::remove(file);
  pid_t rec = spawn({bin("tactile-record"), "-o", file, "--status-period", "0", "-x", "/ignored.*"});
  rawdds::Participant p;
  rawdds::RawTopic img_topic(p, "rt/tactile/left/image_raw", "sensor_msgs::msg::dds_::Image_");
  rawdds::RawTopic hdr_topic(p, "rt/tactile/left/stamp", "std_msgs::msg::dds_::Header_");
  rawdds::RawTopic ign_topic(p, "rt/ignored/stuff", "std_msgs::msg::dds_::Header_");
  rawdds::RawWriter img(p, img_topic, rawdds::Qos{true, false, 100});
  rawdds::RawWriter hdr(p, hdr_topic, rawdds::Qos{false, false, 5});
  rawdds::RawWriter ign(p, ign_topic, rawdds::Qos{true, false, 5});
  ASSERT_TRUE(wait_matched(img, 15s)) << "the recorder never subscribed to the image topic";
  ASSERT_TRUE(wait_matched(hdr, 15s));
  std::this_thread::sleep_for(300ms);  // best-effort reader fully matched too
  std::vector<Published> images, headers;
  for (int i = 0; i < 60; ++i) {
    Published pi{image(i), 1'700'000'000'000'000'000 + i * 10'000'000ll};
    img.write(pi.payload, pi.source_ns);
    images.push_back(pi);
    if (i % 3 == 0) {
      Published ph{mcap::test::header_cdr(i, 7, mcap::test::cat("f", i)), monotonic_ns()};
      hdr.write(ph.payload, ph.source_ns);
      headers.push_back(ph);
      auto junk = mcap::test::header_cdr(0, 0, "x");
      ign.write(junk);
    }
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(500ms);
  ::kill(rec, SIGINT);
  ASSERT_EQ(wait_exit(rec, 20s), 0);

  // What the file holds.
  mcap::Reader r(file);
  const auto& s = r.summary();
  EXPECT_EQ(r.header().profile, "ros2");
  std::map<std::string, uint16_t> by_topic;
  for (const auto& [id, c] : s.channels) by_topic[c.topic] = id;
  ASSERT_TRUE(by_topic.count("/tactile/left/image_raw"));
  ASSERT_TRUE(by_topic.count("/tactile/left/stamp"));
  EXPECT_FALSE(by_topic.count("/ignored/stuff")) << "-x did not exclude";
  const auto& ic = s.channels.at(by_topic["/tactile/left/image_raw"]);
  EXPECT_EQ(ic.message_encoding, "cdr");
  const auto& schema = s.schemas.at(ic.schema_id);
  EXPECT_EQ(schema.name, "sensor_msgs/msg/Image");
  EXPECT_EQ(schema.encoding, "ros2msg");
  EXPECT_EQ(schema.data, typesys::ros2msg_schema(typesys::TypeRegistry::builtin().at("sensor_msgs/msg/Image")));
  auto qos = mcap::parse_qos_profiles(ic.metadata.at("offered_qos_profiles"));
  ASSERT_EQ(qos.size(), 1u);
  EXPECT_TRUE(qos[0].reliable());
  auto hq =
      mcap::parse_qos_profiles(s.channels.at(by_topic["/tactile/left/stamp"]).metadata.at("offered_qos_profiles"));
  ASSERT_EQ(hq.size(), 1u);
  EXPECT_FALSE(hq[0].reliable());
  std::vector<Published> got_img, got_hdr;
  mcap::RecordVisitor v;
  v.on_message = [&](const mcap::Channel& c, const mcap::MessageView& m) {
    Published x{std::vector<uint8_t>(m.data, m.data + m.size), static_cast<int64_t>(m.publish_time)};
    (c.topic == "/tactile/left/image_raw" ? got_img : got_hdr).push_back(std::move(x));
  };
  r.read_sequential(v);
  ASSERT_EQ(got_img.size(), images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(got_img[i].payload, images[i].payload) << i;
    EXPECT_EQ(got_img[i].source_ns, images[i].source_ns) << i;
  }
  EXPECT_EQ(got_hdr.size(), headers.size());  // best effort on loopback: expected complete, checked anyway

  // The independent readers.
  const char* node = std::getenv("TACTILE_NODE");
  std::string src = std::getenv("TACTILE_SOURCE_DIR");
  if (node && *node) {
    ASSERT_TRUE(std::filesystem::exists(src + "/tests/npm/node_modules/@mcap/core"))
        << "run `npm ci --prefix " << src << "/tests/npm` first";
    std::string out = tmp("session.json");
    std::string cmd = std::string(node) + " " + src + "/tests/npm/check.js " + file + " > " + out;
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream f(out);
    nlohmann::json j = nlohmann::json::parse(f);
    size_t k = 0;
    for (const auto& m : j["messages"]) {
      if (m["topic"] != "/tactile/left/image_raw") continue;
      EXPECT_EQ(m["data"]["width"], 64);
      EXPECT_EQ(m["data"]["height"], 48);
      EXPECT_EQ(m["data"]["header"]["frame_id"], "left_optical");
      EXPECT_EQ(m["data"]["header"]["stamp"]["sec"], 1000 + static_cast<int>(k));
      EXPECT_EQ(m["data"]["data"].size(), 64u * 48u);
      EXPECT_EQ(m["data"]["data"][100], (100 * 13 + k * 5) & 0xff);
      ++k;
    }
    EXPECT_EQ(k, images.size());
  }

  // Replay, remapped, into a reader of this test.
  rawdds::RawTopic back_topic(p, "rt/replayed/image", "sensor_msgs::msg::dds_::Image_");
  rawdds::RawReader back(p, back_topic, rawdds::Qos{true, false, 200});
  pid_t rep = spawn({bin("tactile-replay"), file, "--topics", "/tactile/left/image_raw", "--remap",
                     "/tactile/left/image_raw:=/replayed/image", "--wait-for-subscribers", "15", "--rate", "2", "-q",
                     "--keep-timestamps"});
  std::vector<rawdds::RawSample> replayed;
  auto deadline = std::chrono::steady_clock::now() + 30s;
  while (replayed.size() < images.size() && std::chrono::steady_clock::now() < deadline) {
    for (auto& x : back.take(100ms)) replayed.push_back(std::move(x));
  }
  EXPECT_EQ(wait_exit(rep, 20s), 0);
  ASSERT_EQ(replayed.size(), images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(replayed[i].payload, images[i].payload) << i;
    EXPECT_EQ(replayed[i].source_timestamp_ns, images[i].source_ns) << i;
  }
}

TEST(McapRecordReplay, SigkilledRecorderLosesAtMostTheLastSecond) {
  const std::string file = tmp("killed.mcap");
  const std::string fixed = tmp("killed.recovered.mcap");
  std::filesystem::remove(file);
  pid_t rec = spawn({bin("tactile-record"), "-o", file, "--status-period", "0", "--chunk-max-duration", "0.25",
                     "/tactile/right/image_raw"});
  rawdds::Participant p;
  rawdds::RawTopic t(p, "rt/tactile/right/image_raw", "sensor_msgs::msg::dds_::Image_");
  rawdds::RawWriter w(p, t, rawdds::Qos{true, false, 100});
  ASSERT_TRUE(wait_matched(w, 15s));
  std::this_thread::sleep_for(200ms);
  std::vector<Published> sent;
  for (int i = 0; i < 250; ++i) {  // about 2.5 s at 100 Hz
    Published x{image(i), system_ns_for_test()};
    w.write(x.payload, x.source_ns);
    sent.push_back(x);
    std::this_thread::sleep_for(10ms);
  }
  const int64_t kill_time = system_ns_for_test();
  ::kill(rec, SIGKILL);
  wait_exit(rec, 10s);
  // The file has no summary; tactile-mcap recover completes it.
  EXPECT_FALSE(mcap::Reader(file).has_summary());
  ASSERT_EQ(run({bin("tactile-mcap"), "recover", file, "-o", fixed}), 0);
  ASSERT_EQ(run({bin("tactile-mcap"), "doctor", fixed}), 0);
  mcap::Reader r(fixed);
  std::vector<Published> got;
  r.read_indexed([&](const mcap::Channel&, const mcap::MessageView& m) {
    got.push_back({std::vector<uint8_t>(m.data, m.data + m.size), static_cast<int64_t>(m.publish_time)});
  });
  ASSERT_GT(got.size(), 0u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].payload, sent[i].payload) << i;
  size_t older_than_a_second = 0;
  for (const auto& x : sent) older_than_a_second += x.source_ns <= kill_time - 1'000'000'000;
  EXPECT_GE(got.size(), older_than_a_second)
      << "lost more than the last second: kept " << got.size() << " of " << sent.size();
}

TEST(McapRecordReplay, RecordsTheFastDdsCameraService) {
  // The real camera service (Fast DDS) streaming the simulator; the Cyclone recorder takes its samples raw.
  if (!std::filesystem::exists(bin("tactile-camera"))) GTEST_SKIP() << "tactile-camera is not built";
  const std::string file = tmp("camera.mcap");
  std::filesystem::remove(file);
  pid_t cam = spawn(
      {bin("tactile-camera"), "-s", "left=sim", "--size", "320x240", "--encoding", "mono8", "--log-level", "warn"});
  pid_t rec = spawn({bin("tactile-record"), "-o", file, "--status-period", "0", "/tactile/left/image_raw"});
  // Record until 30 frames are in the file's chunks (or give up after 30 s).
  auto deadline = std::chrono::steady_clock::now() + 30s;
  uint64_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline && seen < 30) {
    std::this_thread::sleep_for(500ms);
    mcap::RecoverReport rep;
    std::string snap = tmp("camera_snap.mcap");
    std::filesystem::copy_file(file, snap, std::filesystem::copy_options::overwrite_existing);
    try {
      seen = mcap::Reader(snap).has_summary() ? 30 : 0;
    } catch (const Error&) {
    }
    try {
      std::string fixed = tmp("camera_snap_fixed.mcap");
      seen = std::max<uint64_t>(seen, mcap::recover(snap, fixed).messages);
    } catch (const Error&) {
    }
  }
  ::kill(rec, SIGINT);
  EXPECT_EQ(wait_exit(rec, 20s), 0);
  ::kill(cam, SIGINT);
  wait_exit(cam, 20s);
  ASSERT_GE(seen, 30u) << "the recorder did not get 30 camera frames";
  mcap::Reader r(file);
  const auto& s = r.summary();
  ASSERT_EQ(s.channels.size(), 1u);
  const auto& c = s.channels.begin()->second;
  EXPECT_EQ(c.topic, "/tactile/left/image_raw");
  EXPECT_EQ(s.schemas.at(c.schema_id).name, "sensor_msgs/msg/Image");
  EXPECT_GE(s.statistics->message_count, 30u);
  const char* node = std::getenv("TACTILE_NODE");
  if (node && *node) {
    std::string src = std::getenv("TACTILE_SOURCE_DIR");
    std::string out = tmp("camera.json");
    std::string cmd = std::string(node) + " " + src + "/tests/npm/check.js " + file + " --max-array 16 > " + out;
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream f(out);
    nlohmann::json j = nlohmann::json::parse(f);
    ASSERT_EQ(j["messages"].size(), s.statistics->message_count);
    for (const auto& m : j["messages"]) {
      EXPECT_EQ(m["data"]["width"], 320);
      EXPECT_EQ(m["data"]["height"], 240);
      EXPECT_EQ(m["data"]["encoding"], "mono8");
      EXPECT_EQ(m["data"]["data"]["length"], 320 * 240);
    }
  }
}
