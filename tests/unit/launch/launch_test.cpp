#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/launch/launch.hpp"

using tactile::InvalidInput;
using tactile::launch::parse;

namespace {
tactile::launch::LaunchFile parse_text(const std::string& text, const std::map<std::string, std::string>& o = {}) {
  std::istringstream in(text);
  return parse(in, "inline.yaml", o);
}
}  // namespace

TEST(LaunchFile, ParsesProcessesAndSubstitutesArguments) {
  const auto f = parse_text(R"(
name: demo
args: {sensor: left, rate: "30"}
environment: {TACTILE_LOG_LEVEL: debug}
processes:
  - name: camera
    command: tactile-camera
    args: [--sensor, "${sensor}=sim", --rate, "${rate}"]
  - command: tactile-displacement
    args: [--sensor, "${sensor}"]
    delay: 0.5
    required: false
)", {{"sensor", "right"}});
  EXPECT_EQ(f.name, "demo");
  ASSERT_EQ(f.processes.size(), 2u);
  EXPECT_EQ(f.processes[0].args, (std::vector<std::string>{"--sensor", "right=sim", "--rate", "30"}));
  EXPECT_EQ(f.processes[1].name, "tactile-displacement");
  EXPECT_DOUBLE_EQ(f.processes[1].delay_s, 0.5);
  EXPECT_FALSE(f.processes[1].required);
  EXPECT_EQ(f.environment.at("TACTILE_LOG_LEVEL"), "debug");
}

TEST(LaunchFile, ErrorsNameTheProblem) {
  auto msg = [](const std::string& text, const std::map<std::string, std::string>& o = {}) {
    try {
      parse_text(text, o);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("processes: []").find("non-empty list"), std::string::npos);
  EXPECT_NE(msg("processes: [{name: a}]").find("processes[0] needs a 'command'"), std::string::npos);
  EXPECT_NE(msg("processes: [{command: x, args: ['${nope}']}]").find("unknown launch argument '${nope}'"), std::string::npos);
  EXPECT_NE(msg("args: {a: 1}\nprocesses: [{command: x}]", {{"b", "2"}}).find("no argument 'b'"), std::string::npos);
  EXPECT_NE(msg("processes: [{command: x}, {command: x}]").find("two processes are named 'x'"), std::string::npos);
  EXPECT_NE(msg("processes: [{command: x, delay: -1}]").find("delay"), std::string::npos);
  EXPECT_NE(msg("processes: [{command: x").find("not valid YAML"), std::string::npos);
  EXPECT_THROW(tactile::launch::parse_file("/nonexistent/launch.yaml"), tactile::IoError);
}

TEST(Supervise, RunsStopsAndReportsFailures) {
  auto ok = parse_text(R"(
processes:
  - {name: long, command: /bin/sh, args: [-c, "sleep 30"]}
  - {name: short, command: /bin/sh, args: [-c, "echo hi"], required: false}
)");
  tactile::launch::SuperviseOptions o;
  o.duration = std::chrono::milliseconds(500);
  EXPECT_EQ(tactile::launch::supervise(ok, o), 0);  // stopped by us after the duration
  auto failing = parse_text(R"(
processes:
  - {name: long, command: /bin/sh, args: [-c, "sleep 30"]}
  - {name: bad, command: /bin/sh, args: [-c, "exit 3"]}
)");
  o.duration = std::chrono::milliseconds(20000);
  EXPECT_EQ(tactile::launch::supervise(failing, o), 1);  // a required process failed: everything stops, rc 1
  auto missing = parse_text("processes: [{command: /nonexistent/program}]");
  EXPECT_EQ(tactile::launch::supervise(missing, o), 1);
}
