#pragma once
// Launch files: the processes of a deployment, one YAML document.
//
//   name: sim-pipeline
//   args: {sensor: left, rate: 30}          # defaults, overridden with --set sensor=right
//   environment: {TACTILE_LOG_LEVEL: info}
//   processes:
//     - name: camera
//       command: tactile-camera             # found beside tactile-launch, then on PATH
//       args: [--sensor, "${sensor}=sim", --rate, "${rate}"]
//       delay: 0.5                          # seconds after the previous process started (default 0)
//       required: true                      # the launch stops when it exits (default true)
//       environment: {...}
//
// ${name} is replaced by the launch argument of that name; an unknown name is an error that names it.
#include <chrono>
#include <istream>
#include <map>
#include <string>
#include <vector>

namespace tactile::launch {

struct Process {
  std::string name;
  std::string command;
  std::vector<std::string> args;
  std::map<std::string, std::string> environment;
  double delay_s = 0;
  bool required = true;
};

struct LaunchFile {
  std::string name;
  std::map<std::string, std::string> args;
  std::map<std::string, std::string> environment;
  std::vector<Process> processes;
};

/// Parses a launch file; `origin` names it in errors ("deploy/launch/x.yaml"). overrides replace args.
/// Throws InvalidInput naming the origin and the bad entry.
LaunchFile parse(std::istream& in, const std::string& origin, const std::map<std::string, std::string>& overrides = {});
LaunchFile parse_file(const std::string& path, const std::map<std::string, std::string>& overrides = {});

struct SuperviseOptions {
  /// Stop everything after this long (0: run until a signal or a required process exits).
  std::chrono::milliseconds duration{0};
  /// Where to look for commands first (the folder of tactile-launch).
  std::string bin_dir;
  /// Seconds between SIGINT and SIGKILL when stopping.
  double grace_s = 5.0;
};

/// Starts the processes, prefixes each output line with "[name] ", waits, stops them all (SIGINT, then SIGKILL
/// after the grace period). Returns 0 if every required process ended cleanly (exit 0 or stopped by us), else 1.
int supervise(const LaunchFile& file, const SuperviseOptions& options);

}  // namespace tactile::launch
