// tactile launch FILE: starts the processes of a launch file and supervises them, like `ros2 launch`.
#include <unistd.h>

#include <climits>
#include <cstdio>

#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/launch/launch.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile launch", [&] {
    CLI::App app{"Start every process of a launch file (deploy/launch/*.yaml), prefix their output with their names,\n"
                 "and stop them all on Ctrl-C, when a required one exits, or after --duration."};
    std::string file;
    std::vector<std::string> sets;
    double duration = 0, grace = 5;
    bool dry = false;
    app.add_option("file", file, "launch file (YAML)")->required()->check(CLI::ExistingFile);
    app.add_option("--set", sets, "override a launch argument: --set sensor=right (repeatable)");
    app.add_option("-d,--duration", duration, "stop everything after this many seconds")->check(CLI::NonNegativeNumber);
    app.add_option("--grace", grace, "seconds between SIGINT and SIGKILL when stopping (default 5)")->check(CLI::NonNegativeNumber);
    app.add_flag("--dry-run", dry, "print the commands instead of running them");
    tactile::cli::parse(app, argc, argv);
    std::map<std::string, std::string> overrides;
    for (const auto& s : sets) {
      const auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0) throw tactile::InvalidInput("--set '" + s + "' is not NAME=VALUE");
      overrides[s.substr(0, eq)] = s.substr(eq + 1);
    }
    const auto lf = tactile::launch::parse_file(file, overrides);
    if (dry) {
      for (const auto& p : lf.processes) {
        std::printf("%s:", p.name.c_str());
        for (const auto& [k, v] : p.environment) std::printf(" %s=%s", k.c_str(), v.c_str());
        std::printf(" %s", p.command.c_str());
        for (const auto& a : p.args) std::printf(" %s", a.c_str());
        std::printf("\n");
      }
      return 0;
    }
    char buf[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    std::string bin_dir;
    if (n > 0) {
      buf[n] = '\0';
      bin_dir = std::string(buf).substr(0, std::string(buf).rfind('/'));
    }
    tactile::launch::SuperviseOptions o;
    o.duration = std::chrono::milliseconds(static_cast<int64_t>(duration * 1000));
    o.bin_dir = bin_dir;
    o.grace_s = grace;
    return tactile::launch::supervise(lf, o);
  });
}
