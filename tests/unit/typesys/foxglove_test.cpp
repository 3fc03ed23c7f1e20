// Runs foxglove_check.js: the ros2msg schemas typesys writes must parse with @foxglove/rosmsg and the CDR it
// encodes must decode with @foxglove/rosmsg2-serialization to the same values (the readers Foxglove uses).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "random_value.hpp"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/print.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile/typesys/schema.hpp"

using namespace tactile::typesys;
namespace fs = std::filesystem;

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// JavaScript numbers are doubles: integers beyond 2^53 go as strings (the checker compares text).
void big_ints_to_strings(nlohmann::ordered_json& j) {
  if (j.is_number_unsigned()) {
    if (j.get<std::uint64_t>() > (1ull << 53)) j = std::to_string(j.get<std::uint64_t>());
  } else if (j.is_number_integer()) {
    const auto i = j.get<std::int64_t>();
    if (i > (1ll << 53) || i < -(1ll << 53)) j = std::to_string(i);
  } else if (j.is_structured()) {
    for (auto& e : j) big_ints_to_strings(e);
  }
}

std::string hex(const std::vector<std::uint8_t>& b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (auto x : b) {
    s += digits[x >> 4];
    s += digits[x & 15];
  }
  return s;
}

}  // namespace

TEST(TypesysFoxglove, SchemasParseAndSamplesDecodeToTheSameValues) {
  const std::string source = env("TACTILE_SOURCE_DIR");
  const std::string node = env("TACTILE_NODE");
  ASSERT_FALSE(source.empty()) << "run through ctest (TACTILE_SOURCE_DIR)";
  ASSERT_FALSE(node.empty()) << "node not found at configure time";
  const fs::path modules = fs::path(source) / "tests/npm/node_modules";
  ASSERT_TRUE(fs::exists(modules / "@foxglove/rosmsg"))
      << "npm packages missing: run `npm ci --prefix tests/npm --no-audit --no-fund`";
  const fs::path tmp = env("TACTILE_TEST_TMP").empty() ? fs::temp_directory_path() : fs::path(env("TACTILE_TEST_TMP"));
  fs::create_directories(tmp);

  test::RandomValues rnd(77);
  nlohmann::ordered_json doc;
  doc["types"] = nlohmann::ordered_json::array();
  for (const StructType* t : TypeRegistry::builtin().types()) {
    nlohmann::ordered_json jt;
    jt["name"] = t->ros_name();
    jt["schema"] = ros2msg_schema(*t);
    jt["fields"] = nlohmann::ordered_json::array();
    for (const Member& m : t->members()) jt["fields"].push_back({m.name, m.msg_type()});
    jt["samples"] = nlohmann::ordered_json::array();
    for (int i = 0; i < 40; ++i) {
      const Value v = i == 0 ? Value::defaults(*t) : rnd.of(*t);
      auto value = to_json(v, {.shortest_float32 = false});  // exact: compared with JS doubles
      big_ints_to_strings(value);
      for (Endian e : {Endian::kLittle, Endian::kBig})
        jt["samples"].push_back({{"cdr", hex(encode_cdr(*t, v, {e}))}, {"value", value}});
    }
    doc["types"].push_back(jt);
  }
  const fs::path input = tmp / "typesys_foxglove.json";
  std::ofstream(input) << doc.dump();
  const fs::path out = tmp / "typesys_foxglove.out";
  const std::string cmd = "NODE_PATH='" + modules.string() + "' '" + node + "' '" + source +
                          "/tests/unit/typesys/foxglove_check.js' '" + input.string() + "' > '" + out.string() +
                          "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  const std::string output((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("15 types, 1200 samples: all equal"), std::string::npos) << output;
}
