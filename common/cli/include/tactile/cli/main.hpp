#pragma once
// run_main() wraps a program body: CLI11 errors print usage and exit 2, tactile::InvalidInput exits 2,
// any other exception exits 1, always with "<program>: error: <message>" on stderr.
//
//   int main(int argc, char** argv) {
//     return tactile::cli::run_main("tactile-hz", [&] {
//       CLI::App app{"..."};  ... ; app.parse(argc, argv); ... return 0; });
//   }
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace tactile::cli {

int run_main(const std::string& program, const std::function<int()>& body);

/// Adds the options every DDS program shares: --domain (overrides ROS_DOMAIN_ID).
void add_domain_option(CLI::App& app, int& domain);

}  // namespace tactile::cli
