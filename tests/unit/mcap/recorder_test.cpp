// The recorder (tools/record's library) against a fake Bus: topic selection, schemas from typesys, QoS
// metadata, timestamps, late topics, and samples from several threads.
#include "tactile/record/recorder.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "tactile/core/error.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile/typesys/schema.hpp"
#include "util.hpp"

using namespace tactile;
using namespace tactile::record;

namespace {

class FakeBus : public Bus {
 public:
  std::vector<BusTopic> topics;
  std::map<std::string, std::function<void(BusSample&&)>> subs;
  bool stopped = false;
  std::vector<BusTopic> discover(std::chrono::milliseconds) override { return topics; }
  void subscribe(const BusTopic& t, std::function<void(BusSample&&)> cb) override {
    subs[t.wire_topic] = std::move(cb);
  }
  void stop() override { stopped = true; }
  void send(const std::string& wire, const std::vector<uint8_t>& payload, int64_t src, int64_t rcv) {
    subs.at(wire)(BusSample{payload, src, rcv});
  }
};

}  // namespace

TEST(Selection, LikeRos2BagRecord) {
  Selection none;
  EXPECT_TRUE(none.matches("/tactile/left/events", true));
  EXPECT_FALSE(none.matches("DCPSSomething", false));
  Selection named;
  named.topics = {"/a", "b/c"};
  EXPECT_TRUE(named.matches("/a", true));
  EXPECT_TRUE(named.matches("/b/c", true));
  EXPECT_FALSE(named.matches("/d", true));
  Selection re;
  re.include_regex = "/tactile/.*/events";
  re.exclude_regex = ".*right.*";
  EXPECT_TRUE(re.matches("/tactile/left/events", true));
  EXPECT_FALSE(re.matches("/tactile/right/events", true));
  EXPECT_FALSE(re.matches("/tactile/left/image_raw", true));
  Selection bad;
  bad.include_regex = "([";
  EXPECT_THROW(bad.validate(), InvalidInput);
}

TEST(Recorder, RecordsSelectedTopicsWithSchemasQosAndTimes) {
  FakeBus bus;
  bus.topics = {{"rt/tactile/left/image_raw", "sensor_msgs::msg::dds_::Image_", {{1, 5, 2, 2}}},
                {"rt/tactile/left/hsv", "sensor_msgs::msg::dds_::Image_", {{1, 5, 2, 2}}},
                {"rt/weird", "other_pkg::msg::dds_::Unknown_", {{1, 10, 1, 2}}}};
  const auto img = mcap::test::image_cdr(1, 2, "cam", 2, 2, "mono8", {1, 2, 3, 4});
  RecorderOptions o;
  o.output = mcap::test::tmp_path("recorder.mcap");
  o.selection.exclude_regex = ".*hsv";
  {
    Recorder rec(bus, o);
    rec.poll(std::chrono::milliseconds(0));
    EXPECT_EQ(bus.subs.size(), 2u);
    EXPECT_FALSE(bus.subs.count("rt/tactile/left/hsv"));
    // A topic appearing later is picked up by the next poll.
    bus.topics.push_back({"rt/gripper/state", "tactile_msgs::msg::dds_::GripperState_", {{1, 1, 1, 1}}});
    rec.poll(std::chrono::milliseconds(0));
    EXPECT_EQ(bus.subs.size(), 3u);
    std::thread t1([&] {
      for (int i = 0; i < 100; ++i) bus.send("rt/tactile/left/image_raw", img, 1000 + i, 2000 + i);
    });
    std::thread t2([&] {
      for (int i = 0; i < 100; ++i) bus.send("rt/weird", {0, 1, 0, 0, 9}, 5, 6);
    });
    t1.join();
    t2.join();
    rec.stop();
    EXPECT_TRUE(bus.stopped);
    EXPECT_EQ(rec.messages(), 200u);
  }
  mcap::Reader r(o.output);
  const auto& s = r.summary();
  std::map<std::string, mcap::Channel> ch;
  for (const auto& [id, c] : s.channels) ch[c.topic] = c;
  ASSERT_EQ(ch.size(), 3u);
  const auto& img_schema = s.schemas.at(ch["/tactile/left/image_raw"].schema_id);
  EXPECT_EQ(img_schema.name, "sensor_msgs/msg/Image");
  EXPECT_EQ(img_schema.data, typesys::ros2msg_schema(typesys::TypeRegistry::builtin().at("sensor_msgs/msg/Image")));
  const auto& gs = s.schemas.at(ch["/gripper/state"].schema_id);
  EXPECT_EQ(gs.name, "tactile_msgs/msg/GripperState");
  EXPECT_EQ(gs.encoding, "ros2msg");
  const auto& weird = s.schemas.at(ch["/weird"].schema_id);
  EXPECT_EQ(weird.encoding, "");  // unknown type: no schema available
  EXPECT_EQ(weird.name, "other_pkg/msg/Unknown");
  auto q = mcap::parse_qos_profiles(ch["/tactile/left/image_raw"].metadata.at("offered_qos_profiles"));
  ASSERT_EQ(q.size(), 1u);
  EXPECT_FALSE(q[0].reliable());
  EXPECT_EQ(q[0].depth, 5);
  std::vector<uint64_t> logs, pubs;
  mcap::ReadOptions ro;
  ro.channels = {ch["/tactile/left/image_raw"].id};
  r.read_indexed(
      [&](const mcap::Channel&, const mcap::MessageView& m) {
        logs.push_back(m.log_time);
        pubs.push_back(m.publish_time);
        EXPECT_EQ(std::vector<uint8_t>(m.data, m.data + m.size), img);
      },
      ro);
  ASSERT_EQ(logs.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(logs[static_cast<size_t>(i)], 2000u + static_cast<uint64_t>(i));  // log time = reception
    EXPECT_EQ(pubs[static_cast<size_t>(i)], 1000u + static_cast<uint64_t>(i));  // publish time = source stamp
  }
}
