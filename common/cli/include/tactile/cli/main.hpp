#pragma once
// run_main() wraps a program body: --help exits 0, CLI11 usage errors print usage and exit 2,
// tactile::InvalidInput exits 2, any other exception exits 1, always with "<program>: error: <message>" on stderr.
//
//   int main(int argc, char** argv) {
//     return tactile::cli::run_main("tactile-hz", [&] {
//       CLI::App app{"..."};  ... ; tactile::cli::parse(app, argc, argv); ... return 0; });
//   }
#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>

namespace tactile::cli {

/// Thrown by parse() once CLI11 has printed the help or the usage error; run_main returns `code`.
struct Exit {
  int code = 0;
};

int run_main(const std::string& program, const std::function<int()>& body);

/// Parses the command line inside run_main's body: --help (or --help-all) prints the help and run_main returns
/// 0; a usage error prints CLI11's message and run_main returns 2 (never CLI11's own codes such as 105 or 109).
void parse(CLI::App& app, int argc, const char* const* argv);

/// Adds the options every DDS program shares: --domain (overrides ROS_DOMAIN_ID).
void add_domain_option(CLI::App& app, int& domain);

/// The options every service shares: --domain, --profile (Fast DDS XML profile), --log-level.
struct ServiceOptions {
  int domain = -1;  ///< -1: ROS_DOMAIN_ID, else 0
  std::string profile;
  std::string log_level;
  std::optional<int> domain_id() const { return domain >= 0 ? std::optional<int>(domain) : std::nullopt; }
};
void add_service_options(CLI::App& app, ServiceOptions& options);

}  // namespace tactile::cli
