#include "tactile/cli/main.hpp"

#include <cstdio>
#include <cstdlib>

#include "tactile/core/error.hpp"

namespace tactile::cli {

int run_main(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Exit& e) {
    return e.code;
  } catch (const CLI::ParseError& e) {
    // A body that called app.parse() itself: CLI11 has not printed anything yet.
    if (e.get_exit_code() == 0) {
      std::fprintf(stderr, "%s: --help is not wired in this program; see its documentation\n", program.c_str());
      return 0;
    }
    std::fprintf(stderr, "%s: error: %s\nRun '%s --help' for usage.\n", program.c_str(), e.what(), program.c_str());
    return 2;
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 1;
  }
}

void parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the help (stdout) or the error and usage hint (stderr)
    throw Exit{rc == 0 ? 0 : 2};
  }
}

void add_domain_option(CLI::App& app, int& domain) {
  app.add_option("--domain", domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
}

void add_service_options(CLI::App& app, ServiceOptions& options) {
  add_domain_option(app, options.domain);
  app.add_option("--profile", options.profile,
                 "Fast DDS participant profile name, from the XML in FASTRTPS_DEFAULT_PROFILES_FILE (docs/dds.md)");
  app.add_option("--log-level", options.log_level,
                 "trace, debug, info, warn, error, off (default: TACTILE_LOG_LEVEL, else info)");
}

}  // namespace tactile::cli
