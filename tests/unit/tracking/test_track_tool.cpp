// tactile-track end to end: a simulated video (worst conditions) in, the authors' CSV layout out.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {
std::string bin(const std::string& name) {
  const char* d = std::getenv("TACTILE_BIN_DIR");
  return (d ? std::string(d) : std::string(".")) + "/" + name;
}
std::filesystem::path tmp_dir() {
  const char* t = std::getenv("TACTILE_TEST_TMP");
  std::filesystem::path p = t ? t : std::filesystem::temp_directory_path() / "tracking_tool_test";
  std::filesystem::create_directories(p);
  return p;
}
int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(TrackTool, TracksAWorstCaseVideoIntoTheAuthorsCsv) {
  const auto dir = tmp_dir();
  const auto video = dir / "worst.mp4", csv = dir / "fields.csv", log = dir / "log.txt";
  ASSERT_EQ(run(bin("tactile-track") + " --make-sim-video " + video.string() +
                " --worst --size 320x240 --episodes 3 --seed 5 > /dev/null"),
            0);
  ASSERT_EQ(run(bin("tactile-track") + " " + video.string() + " --csv " + csv.string() + " > " + log.string()), 0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind(",0,1,2,", 0), 0u) << header;
  int rows = 0;
  std::string line;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 1800);  // 900 dX then 900 dY
  // 3 episodes of 60 frames: one column per frame.
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 180);
  // The marker set is never lost: the summary counts no covered frame.
  std::ifstream l(log);
  std::stringstream ss;
  ss << l.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("180 frames:"), std::string::npos) << text.substr(text.size() > 300 ? text.size() - 300 : 0);
  EXPECT_NE(text.find(" covered 0,"), std::string::npos) << text.substr(text.size() > 300 ? text.size() - 300 : 0);
}

TEST(TrackTool, ErrorsHaveExitCodes) {
  EXPECT_EQ(run(bin("tactile-track") + " /nonexistent/video.mp4 2> /dev/null"), 1);
  EXPECT_EQ(run(bin("tactile-track") + " --no-such-option 2> /dev/null > /dev/null"), 2);
  EXPECT_EQ(run(bin("tactile-track") + " > /dev/null 2>&1"), 2);
}
