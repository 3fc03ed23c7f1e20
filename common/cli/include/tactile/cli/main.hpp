#pragma once
// run_main() wraps a program body: CLI11 errors print usage and exit 2, tactile::InvalidInput exits 2,
// any other exception exits 1, always with "<program>: error: <message>" on stderr.
//
//   int main(int argc, char** argv) {
//     return tactile::cli::run_main("tactile-hz", [&] {
//       CLI::App app{"..."};  ... ; TACTILE_CLI_PARSE(app, argc, argv); ... return 0; });
//   }
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

/// Parses the command line inside run_main's body: --help prints and returns 0, a usage error prints CLI11's
/// message and returns 2 (CLI11_PARSE would return CLI11's own codes, e.g. 105).
#define TACTILE_CLI_PARSE(app, argc, argv)                 \
  do {                                                     \
    try {                                                  \
      (app).parse((argc), (argv));                         \
    } catch (const CLI::ParseError& tactile_cli_error_) {  \
      const int rc_ = (app).exit(tactile_cli_error_);      \
      return rc_ == 0 ? 0 : 2;                             \
    }                                                      \
  } while (0)

namespace tactile::cli {

int run_main(const std::string& program, const std::function<int()>& body);

/// Adds the options every DDS program shares: --domain (overrides ROS_DOMAIN_ID).
void add_domain_option(CLI::App& app, int& domain);

}  // namespace tactile::cli
