#pragma once
// A fresh, empty folder for a test's files: under $TACTILE_TEST_TMP (set per test by tactile_add_test, inside
// the build tree) or, when a test binary runs by hand, under the system's temp folder in `fallback`.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace tactile::test {

inline std::filesystem::path scratch_dir(const std::string& name, const std::string& fallback = "tactile-test") {
  const char* t = std::getenv("TACTILE_TEST_TMP");
  const std::filesystem::path base = t != nullptr ? std::filesystem::path(t) : std::filesystem::temp_directory_path() / fallback;
  const std::filesystem::path p = base / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace tactile::test
