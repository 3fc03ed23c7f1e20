#pragma once
// Shared helpers of the mcap tests: temp paths, file bytes, writing a standard test file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cdr.hpp"
#include "tactile/mcap/writer.hpp"

namespace tactile::mcap::test {

inline std::string tmp_path(const std::string& name) {
  const char* d = std::getenv("TACTILE_TEST_TMP");
  std::filesystem::path dir = d ? d : std::filesystem::temp_directory_path() / "tactile-mcap-test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Test names for suites parameterised by compression: zstd, lz4, none.
inline std::string compression_param_name(const ::testing::TestParamInfo<Compression>& p) {
  auto n = compression_name(p.param);
  return n.empty() ? std::string("none") : std::string(n);
}

/// One message as written, for comparison with what is read back.
struct Written {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time;
  uint64_t publish_time;
  std::string data;
};

/// Writes `count` messages alternating over a Header channel and an Image channel (small images whose
/// pixels depend on the index); returns what was written.
inline std::vector<Written> write_sample(const std::string& path, WriterOptions opt, int count,
                                         uint64_t t0 = 1'700'000'000'000'000'000ull, uint64_t step_ns = 10'000'000) {
  Writer w(path, opt);
  uint16_t sh = w.add_schema("std_msgs/msg/Header", "ros2msg", header_schema());
  uint16_t si = w.add_schema("sensor_msgs/msg/Image", "ros2msg", image_schema());
  uint16_t ch = w.add_channel(sh, "/tactile/left/header", "cdr", {{"offered_qos_profiles", ""}});
  uint16_t ci = w.add_channel(si, "/tactile/left/image_raw", "cdr", {{"offered_qos_profiles", ""}});
  std::vector<Written> out;
  for (int i = 0; i < count; ++i) {
    uint64_t t = t0 + static_cast<uint64_t>(i) * step_ns;
    std::vector<uint8_t> d;
    uint16_t channel;
    if (i % 2 == 0) {
      d = header_cdr(static_cast<int32_t>(t / 1'000'000'000), static_cast<uint32_t>(t % 1'000'000'000),
                     cat("frame_", i));
      channel = ch;
    } else {
      std::vector<uint8_t> px(16 * 8);
      for (size_t k = 0; k < px.size(); ++k) px[k] = static_cast<uint8_t>((k * 7 + static_cast<size_t>(i)) & 0xff);
      d = image_cdr(static_cast<int32_t>(t / 1'000'000'000), static_cast<uint32_t>(t % 1'000'000'000), "cam", 8, 16,
                    "mono8", px);
      channel = ci;
    }
    uint32_t seq = static_cast<uint32_t>(i / 2 + 1);
    w.write(channel, t, t - 1000, d.data(), d.size());
    out.push_back({channel, seq, t, t - 1000, std::string(d.begin(), d.end())});
  }
  w.close();
  return out;
}

}  // namespace tactile::mcap::test
