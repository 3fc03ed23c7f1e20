// The independent check: files written by tactile::mcap are read by @mcap/core (stream and indexed
// readers, CRCs validated) and every message is decoded from its ros2msg schema by @foxglove/rosmsg +
// @foxglove/rosmsg2-serialization (tests/npm/check.js); the decoded values must be what was written.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tactile/mcap/writer.hpp"
#include "util.hpp"

using namespace tactile::mcap;
using namespace tactile::mcap::test;
using nlohmann::json;

namespace {

std::string script() { return std::string(std::getenv("TACTILE_SOURCE_DIR")) + "/tests/npm/check.js"; }

json run_check(const std::string& file) {
  const char* node = std::getenv("TACTILE_NODE");
  if (!node || !*node) ADD_FAILURE() << "TACTILE_NODE is not set (node not found when configuring)";
  std::string modules = std::string(std::getenv("TACTILE_SOURCE_DIR")) + "/tests/npm/node_modules/@mcap/core";
  if (!std::filesystem::exists(modules)) {
    ADD_FAILURE() << "npm packages missing: run `npm ci --prefix " << std::getenv("TACTILE_SOURCE_DIR")
                  << "/tests/npm` first";
    return {};
  }
  std::string cmd = std::string(node) + " " + script() + " " + file + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 65536> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int rc = ::pclose(p);
  EXPECT_EQ(rc, 0) << out;
  if (rc != 0) return {};
  return json::parse(out);
}

class NodeReader : public ::testing::TestWithParam<Compression> {};

}  // namespace

TEST_P(NodeReader, DecodesHeaderAndImageMessages) {
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 1500;
  std::string path = tmp_path(
      "npm_" +
      (compression_name(GetParam()).empty() ? std::string("none") : std::string(compression_name(GetParam()))) +
      ".mcap");
  auto written = write_sample(path, opt, 40);
  json j = run_check(path);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["header"]["profile"], "ros2");
  ASSERT_EQ(j["messages"].size(), written.size());
  EXPECT_EQ(j["indexedMessages"], written.size());
  ASSERT_EQ(j["schemas"].size(), 2u);
  EXPECT_EQ(j["schemas"][1]["name"], "sensor_msgs/msg/Image");
  EXPECT_EQ(j["schemas"][1]["encoding"], "ros2msg");
  EXPECT_EQ(j["channels"][0]["messageEncoding"], "cdr");
  EXPECT_EQ(j["channels"][1]["topic"], "/tactile/left/image_raw");
  EXPECT_TRUE(j["channels"][1]["metadata"].contains("offered_qos_profiles"));
  EXPECT_EQ(j["statistics"]["messageCount"], std::to_string(written.size()));
  for (size_t i = 0; i < written.size(); ++i) {
    const json& m = j["messages"][i];
    const Written& w = written[i];
    EXPECT_EQ(m["channelId"], w.channel);
    EXPECT_EQ(m["sequence"], w.sequence);
    EXPECT_EQ(m["logTime"], std::to_string(w.log_time));
    EXPECT_EQ(m["publishTime"], std::to_string(w.publish_time));
    EXPECT_EQ(m["size"], w.data.size());
    int32_t sec = static_cast<int32_t>(w.log_time / 1'000'000'000);
    uint32_t nsec = static_cast<uint32_t>(w.log_time % 1'000'000'000);
    if (i % 2 == 0) {
      EXPECT_EQ(m["data"]["stamp"]["sec"], sec);
      EXPECT_EQ(m["data"]["stamp"]["nanosec"], nsec);
      EXPECT_EQ(m["data"]["frame_id"], cat("frame_", i));
    } else {
      const json& img = m["data"];
      EXPECT_EQ(img["header"]["stamp"]["sec"], sec);
      EXPECT_EQ(img["header"]["frame_id"], "cam");
      EXPECT_EQ(img["height"], 8);
      EXPECT_EQ(img["width"], 16);
      EXPECT_EQ(img["encoding"], "mono8");
      EXPECT_EQ(img["step"], 16);
      ASSERT_EQ(img["data"].size(), 128u);
      for (size_t k = 0; k < 128; ++k) EXPECT_EQ(img["data"][k], (k * 7 + i) & 0xff) << i << " " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(All, NodeReader, ::testing::Values(Compression::Zstd, Compression::Lz4, Compression::None),
                         compression_param_name);

TEST(NodeReader, DecodesAlignmentHeavyTypesAndRecoveredFiles) {
  std::string path = tmp_path("npm_mixed.mcap");
  std::vector<std::vector<float>> values = {{}, {1.5f}, {-2.25f, 3.0f, 1e-3f}};
  {
    WriterOptions opt;
    opt.chunk_size = 100;
    Writer w(path, opt);
    uint16_t s = w.add_schema("tactile_test/msg/Mixed", "ros2msg", mixed_schema());
    uint16_t c = w.add_channel(s, "/mixed", "cdr", {{"offered_qos_profiles", "- history: 1\n  depth: 10\n"}});
    for (int i = 0; i < 3; ++i) {
      auto d = mixed_cdr(i % 2 == 1, -1234567890123ll * (i + 1), 0.1 * i, values[static_cast<size_t>(i)],
                         std::vector<std::string>(static_cast<size_t>(i), cat("n", i)));
      w.write(c, static_cast<uint64_t>(100 + i), static_cast<uint64_t>(90 + i), d.data(), d.size());
    }
  }
  json j = run_check(path);
  ASSERT_FALSE(j.is_null());
  ASSERT_EQ(j["messages"].size(), 3u);
  EXPECT_EQ(j["channels"][0]["metadata"]["offered_qos_profiles"], "- history: 1\n  depth: 10\n");
  for (int i = 0; i < 3; ++i) {
    const json& d = j["messages"][static_cast<size_t>(i)]["data"];
    EXPECT_EQ(d["flag"], i % 2 == 1);
    EXPECT_EQ(d["big"], std::to_string(-1234567890123ll * (i + 1)));
    EXPECT_DOUBLE_EQ(d["x"].get<double>(), 0.1 * i);
    ASSERT_EQ(d["values"].size(), values[static_cast<size_t>(i)].size());
    for (size_t k = 0; k < values[static_cast<size_t>(i)].size(); ++k) {
      EXPECT_FLOAT_EQ(d["values"][k].get<float>(), values[static_cast<size_t>(i)][k]);
    }
    EXPECT_EQ(d["names"].size(), static_cast<size_t>(i));
  }
}
