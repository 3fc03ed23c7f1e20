// Playback selection and order (tactile::mcap::Player) and the ros2 profile helpers.
#include "tactile/mcap/player.hpp"

#include <gtest/gtest.h>

#include "tactile/core/error.hpp"
#include "tactile/mcap/ros2.hpp"
#include "util.hpp"

using namespace tactile::mcap;
using namespace tactile::mcap::test;

namespace {

std::vector<Written> play(const std::string& path, PlayOptions o, PlayStats* st = nullptr) {
  Reader r(path);
  Player p(r, o);
  std::vector<Written> got;
  std::atomic<bool> stop{false};
  PlayStats s = p.play(
      [&](const PlayedMessage& m) {
        got.push_back(
            {m.channel->id, m.sequence, m.log_time, m.publish_time, std::string(m.data->begin(), m.data->end())});
        if (o.loop && got.size() >= 25) stop = true;
      },
      stop);
  if (st) *st = s;
  return got;
}

}  // namespace

TEST(McapPlayer, PlaysEverythingInOrderNeverEarly) {
  std::string path = tmp_path("play.mcap");
  WriterOptions wo;
  wo.chunk_size = 500;
  auto written = write_sample(path, wo, 20, 1'000'000'000, 5'000'000);  // 20 messages over 95 ms
  PlayOptions o;
  o.rate = 4.0;
  PlayStats st;
  auto got = play(path, o, &st);
  ASSERT_EQ(got.size(), written.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].data, written[i].data);
    EXPECT_EQ(got[i].log_time, written[i].log_time);
  }
  ASSERT_EQ(st.lateness_ns.size(), 20u);
  for (int64_t l : st.lateness_ns) EXPECT_GE(l, 0);
  EXPECT_EQ(st.loops, 1);
}

TEST(McapPlayer, RangeOffsetChannelsAndLoop) {
  std::string path = tmp_path("play_sel.mcap");
  auto written = write_sample(path, WriterOptions{}, 20, 1'000'000'000, 1'000'000);
  PlayOptions o;
  o.rate = 10.0;
  o.start_offset_ns = 5'000'000;      // skip the first 5 messages
  o.end_time = written[14].log_time;  // up to message 14
  o.channels = {2};                   // odd messages only
  auto got = play(path, o);
  std::vector<uint64_t> times;
  for (const auto& g : got) times.push_back(g.log_time);
  EXPECT_EQ(times, (std::vector<uint64_t>{written[5].log_time, written[7].log_time, written[9].log_time,
                                          written[11].log_time, written[13].log_time}));
  PlayOptions l;
  l.rate = 20.0;
  l.loop = true;
  PlayStats st;
  auto looped = play(path, l, &st);
  EXPECT_GE(looped.size(), 25u);
  EXPECT_EQ(looped[20].data, written[0].data);
  EXPECT_THROW(
      {
        Reader r(path);
        PlayOptions bad;
        bad.rate = 0;
        Player p(r, bad);
      },
      tactile::InvalidInput);
}

TEST(McapRos2, QosProfilesRoundTripAndParseRosbag2Words) {
  std::vector<Ros2Qos> q = {{1, 5, 2, 2}, {1, 1, 1, 1}};
  std::string y = qos_profiles_yaml(q);
  EXPECT_NE(y.find("reliability: 2"), std::string::npos);
  EXPECT_EQ(parse_qos_profiles(y), q);
  auto words =
      parse_qos_profiles("- history: keep_last\n  depth: 7\n  reliability: reliable\n  durability: volatile\n");
  ASSERT_EQ(words.size(), 1u);
  EXPECT_EQ(words[0], (Ros2Qos{1, 7, 1, 2}));
  EXPECT_TRUE(parse_qos_profiles("").empty());
  EXPECT_THROW(parse_qos_profiles("history: [1"), tactile::InvalidInput);
  EXPECT_THROW(parse_qos_profiles("just text"), tactile::InvalidInput);
  EXPECT_EQ(ros_topic_from_wire("rt/tactile/left/image_raw"), "/tactile/left/image_raw");
  EXPECT_EQ(ros_topic_from_wire("DCPSParticipant"), "DCPSParticipant");
  EXPECT_EQ(wire_topic_from_ros("/tactile/left/events"), "rt/tactile/left/events");
  EXPECT_EQ(wire_topic_from_ros("gripper/state"), "rt/gripper/state");
}
