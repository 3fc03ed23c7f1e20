#include "tactile/cli/main.hpp"

#include <cstdio>
#include <cstdlib>

#include "tactile/core/error.hpp"

namespace tactile::cli {

int run_main(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const CLI::CallForHelp&) {
    return 0;  // help was printed by the App's exit handler below
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return 0;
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

void add_domain_option(CLI::App& app, int& domain) {
  app.add_option("--domain", domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
}

}  // namespace tactile::cli
