// tactile info on dataset files: counts per split and class, objects, frames, and the windows whose displacement no gel
// reaches (a tracking failure in the pipeline that made them), listed by seed; clear errors for a damaged file.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch.hpp"
#include "tactile/dataset/dataset.hpp"

using namespace tactile;

namespace {
std::string bin(const std::string& name) {
  const char* d = std::getenv("TACTILE_BIN_DIR");
  return (d ? std::string(d) : std::string(".")) + "/" + name;
}
// Runs a command, returns its exit code and its output (stdout and stderr).
int run(const std::string& cmd, std::string& out) {
  out.clear();
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int rc = pclose(p);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
dataset::Sample window(EventClass c, dataset::Split s, const std::string& object, uint64_t seed, float peak) {
  dataset::Sample w;
  w.label = c;
  w.split = s;
  w.object = object;
  w.seed = seed;
  for (int t = 0; t < 30; ++t) {
    Field f(30, 30);
    f.x(3, 4) = 0.1f * static_cast<float>(t);
    f.y(3, 4) = t == 29 ? peak : 0.f;
    w.frames.push_back(f);
  }
  return w;
}
}  // namespace

TEST(InfoTool, SummarisesADatasetAndListsImplausibleWindows) {
  const auto dir = test::scratch_dir("info_dataset");
  dataset::Dataset d;
  d.metadata = {{"generator", "info_tool_test"}, {"sensor", "fv640 640x480"}};
  d.samples.push_back(window(EventClass::Stable, dataset::Split::Train, "pen", 11, 5.f));
  d.samples.push_back(window(EventClass::Stable, dataset::Split::Train, "pen", 12, 7.f));
  d.samples.push_back(window(EventClass::RotationalSlip, dataset::Split::Validation, "bottle", 13, 20.f));
  d.samples.push_back(window(EventClass::RotationalSlip, dataset::Split::HeldOut, "marker_pen", 987654321, 370.f));
  const auto file = dir / "small.tds";
  dataset::write_dataset(file, d);
  std::string out;
  ASSERT_EQ(run(bin("tactile-info") + " " + file.string(), out), 0) << out;
  EXPECT_NE(out.find("4 windows"), std::string::npos) << out;
  EXPECT_NE(out.find("generator: info_tool_test"), std::string::npos) << out;
  EXPECT_NE(out.find("30 frames of 30x30 at 30 Hz"), std::string::npos) << out;
  EXPECT_NE(out.find("held_out   1: marker_pen"), std::string::npos) << out;
  // The stable row: 2 train, 0 validation, 0 held-out.
  const auto row = out.find("stable");
  ASSERT_NE(row, std::string::npos) << out;
  std::istringstream stable(out.substr(row + 6, out.find('\n', row) - row - 6));
  int train = -1, val = -1, held = -1;
  stable >> train >> val >> held;
  EXPECT_EQ(train, 2);
  EXPECT_EQ(val, 0);
  EXPECT_EQ(held, 0);
  EXPECT_NE(out.find("Beyond 60 px:      1 window "), std::string::npos) << out;
  EXPECT_NE(out.find("370.0 px  held_out   rotational_slip    marker_pen       seed 987654321"), std::string::npos)
      << out;
  // A lower bound lists the validation window too, largest first.
  ASSERT_EQ(run(bin("tactile-info") + " --suspect-px 10 " + file.string(), out), 0) << out;
  EXPECT_NE(out.find("Beyond 10 px:      2 windows"), std::string::npos) << out;
  EXPECT_LT(out.find("seed 987654321"), out.find("seed 13"));
}

TEST(InfoTool, DamagedDatasetsAndBadOptionsGiveClearErrors) {
  const auto dir = test::scratch_dir("info_damaged");
  dataset::Dataset d;
  d.samples.push_back(window(EventClass::Stable, dataset::Split::Train, "pen", 11, 5.f));
  const auto file = dir / "whole.tds";
  dataset::write_dataset(file, d);
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    bytes = ss.str();
  }
  const auto cut = dir / "cut.tds";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::string out;
  EXPECT_EQ(run(bin("tactile-info") + " " + cut.string(), out), 2) << out;  // invalid input
  EXPECT_NE(out.find("cut.tds"), std::string::npos) << out;  // the message names the file and the damage
  EXPECT_NE(out.find("truncated"), std::string::npos) << out;
  EXPECT_EQ(run(bin("tactile-info") + " --suspect-px -3 " + file.string(), out), 2) << out;
  EXPECT_EQ(run(bin("tactile-info") + " /nonexistent.tds", out), 2) << out;
}
