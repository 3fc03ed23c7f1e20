#include "tactile/typesys/print.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "random_value.hpp"
#include "tactile/core/error.hpp"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile/typesys/schema.hpp"

using namespace tactile::typesys;

namespace {
const StructType& type(const char* name) { return TypeRegistry::builtin().at(name); }
}  // namespace

TEST(TypesysYaml, PrintsLikeRos2TopicEcho) {
  const StructType& t = type("tactile_msgs/msg/Diagnostics");
  Value v = Value::defaults(t);
  v["header"]["stamp"]["sec"] = 12;
  v["header"]["stamp"]["nanosec"] = 500u;
  v["header"]["frame_id"] = "";
  v["process"] = "displacement";
  v["sensor"] = "left";
  v["level"] = 1u;
  v["message"] = "rate: low";
  v["input_rate_hz"] = 0.1f;
  v["output_rate_hz"] = std::numeric_limits<double>::quiet_NaN();
  v["latency_p50_ms"] = 2.0;
  v["latency_p90_ms"] = -std::numeric_limits<double>::infinity();
  v["received"] = std::uint64_t{18446744073709551615ull};
  Value c = Value::defaults(type("tactile_msgs/msg/Counter"));
  c["name"] = "bad_shape";
  c["value"] = 3u;
  v["counters"].as_list().push_back(c);
  EXPECT_EQ(to_yaml(v),
            "header:\n"
            "  stamp:\n"
            "    sec: 12\n"
            "    nanosec: 500\n"
            "  frame_id: ''\n"
            "process: displacement\n"
            "sensor: left\n"
            "level: 1\n"
            "message: 'rate: low'\n"
            "input_rate_hz: 0.1\n"
            "output_rate_hz: .nan\n"
            "latency_p50_ms: 2.0\n"
            "latency_p90_ms: -.inf\n"
            "latency_p99_ms: 0.0\n"
            "received: 18446744073709551615\n"
            "published: 0\n"
            "rejected: 0\n"
            "counters:\n"
            "- name: bad_shape\n"
            "  value: 3\n");
}

TEST(TypesysYaml, ListsAreTruncatedUnlessFull) {
  const StructType& t = type("tactile_msgs/msg/DisplacementField");
  Value v = Value::defaults(t);
  for (int i = 0; i < 200; ++i) v["dx"].as_list().emplace_back(i * 0.5);
  v["sensor"] = std::string(300, 'a');
  const std::string def = to_yaml(v);
  EXPECT_NE(def.find("- 63.5\n- '...'\ndy: []\n"), std::string::npos) << def;
  EXPECT_EQ(def.find("- 64.0\n"), std::string::npos);
  EXPECT_NE(def.find("sensor: " + std::string(128, 'a') + "...\n"), std::string::npos);
  TextOptions full;
  full.truncate_length = 0;
  const std::string all = to_yaml(v, full);
  EXPECT_NE(all.find("- 99.5\ndy: []\n"), std::string::npos);
  EXPECT_NE(all.find("sensor: " + std::string(300, 'a') + "\n"), std::string::npos);
  TextOptions no_arr;
  no_arr.no_arrays = true;
  no_arr.no_strings = true;
  const std::string hidden = to_yaml(v, no_arr);
  EXPECT_NE(hidden.find("dx: '<sequence type: float32[], length: 200>'\n"), std::string::npos) << hidden;
  EXPECT_NE(hidden.find("sensor: '<string length: 300>'\n"), std::string::npos) << hidden;
  TextOptions flow;
  flow.flow_numeric_lists = true;
  flow.truncate_length = 3;
  EXPECT_NE(to_yaml(v, flow).find("dx: [0.0, 0.5, 1.0, '...']\n"), std::string::npos) << to_yaml(v, flow);
}

TEST(TypesysYaml, StringsAreQuotedWhenYamlWouldMisreadThem) {
  const StructType& t = type("std_msgs/msg/Header");
  Value v = Value::defaults(t);
  auto line = [&](const std::string& s) {
    v["frame_id"] = s;
    const std::string y = to_yaml(v);
    return y.substr(y.find("frame_id: ") + 10);
  };
  EXPECT_EQ(line("camera"), "camera\n");
  EXPECT_EQ(line("true"), "'true'\n");
  EXPECT_EQ(line("12"), "'12'\n");
  EXPECT_EQ(line("it's"), "it's\n");
  EXPECT_EQ(line("'x"), "'''x'\n");
  EXPECT_EQ(line("a\nb"), "\"a\\nb\"\n");
  EXPECT_EQ(line("- x"), "'- x'\n");
  EXPECT_EQ(line("\xff"), "\xef\xbf\xbd\n");
}

TEST(TypesysYaml, StructListsAndNestedIndentation) {
  const StructType& t = type("tactile_msgs/msg/PredictedFields");
  Value v = Value::defaults(t);
  Value s = Value::defaults(type("builtin_interfaces/msg/Time"));
  s["sec"] = 1;
  v["stamps"].as_list() = {s, s};
  const std::string y = to_yaml(v);
  EXPECT_NE(y.find("stamps:\n- sec: 1\n  nanosec: 0\n- sec: 1\n  nanosec: 0\ndx: []\n"), std::string::npos) << y;
  const StructType& img = type("sensor_msgs/msg/Image");
  Value iv = Value::defaults(img);
  iv["data"] = Value::Bytes{1, 255};
  EXPECT_NE(to_yaml(iv).find("data:\n- 1\n- 255\n"), std::string::npos) << to_yaml(iv);
}

TEST(TypesysJson, RoundTripsEveryType) {
  test::RandomValues rnd(5);
  for (const StructType* t : TypeRegistry::builtin().types()) {
    for (int i = 0; i < 20; ++i) {
      const Value v = rnd.of(*t);
      const auto j = to_json(v);
      const Value back = from_json(*t, nlohmann::ordered_json::parse(j.dump()));
      ASSERT_EQ(back, v) << t->ros_name() << " " << j.dump();
      ASSERT_EQ(encode_cdr(*t, back), encode_cdr(*t, v));
    }
  }
}

TEST(TypesysJson, MemberOrderAndErrors) {
  const StructType& t = type("builtin_interfaces/msg/Time");
  Value v = Value::defaults(t);
  v["sec"] = -1;
  EXPECT_EQ(to_json(v).dump(), R"({"sec":-1,"nanosec":0})");
  EXPECT_THROW(from_json(t, nlohmann::ordered_json::parse(R"({"sec":1,"bogus":2})")), tactile::InvalidInput);
  EXPECT_THROW(from_json(t, nlohmann::ordered_json::parse(R"({"sec":3000000000})")), tactile::InvalidInput);
  EXPECT_THROW(from_json(t, nlohmann::ordered_json::parse(R"({"nanosec":-1})")), tactile::InvalidInput);
  EXPECT_THROW(from_json(t, nlohmann::ordered_json::parse(R"({"sec":"1"})")), tactile::InvalidInput);
  // Missing members take their defaults.
  EXPECT_EQ(from_json(t, nlohmann::ordered_json::parse(R"({"nanosec":5})"))["nanosec"].as_uint(), 5u);
  const StructType& e = type("tactile_msgs/msg/ContactEvent");
  try {
    from_json(e, nlohmann::ordered_json::parse(R"({"probabilities":[1,2,3]})"));
    FAIL();
  } catch (const tactile::InvalidInput& err) {
    EXPECT_NE(std::string(err.what()).find("probabilities: array float[7] needs 7 elements"), std::string::npos)
        << err.what();
  }
  try {
    from_json(type("tactile_msgs/msg/Diagnostics"), nlohmann::ordered_json::parse(R"({"counters":[{"value":-3}]})"));
    FAIL();
  } catch (const tactile::InvalidInput& err) {
    EXPECT_NE(std::string(err.what()).find("counters[0].value"), std::string::npos) << err.what();
  }
}

TEST(TypesysSchema, Ros2msgLayoutAsRosbag2WritesIt) {
  const SchemaOptions bare{.comments = false};
  const std::string sep = "\n" + std::string(80, '=') + "\n";
  // Direct dependencies in name order, each followed by its own, each type once.
  EXPECT_EQ(ros2msg_schema(type("tactile_msgs/msg/ContactEvent"), bare),
            "std_msgs/Header header\n"
            "string sensor\n"
            "uint8 class_id\n"
            "string class_name\n"
            "float32[7] probabilities\n"
            "builtin_interfaces/Time window_start\n"
            "builtin_interfaces/Time window_end\n"
            "string model_name\n" +
                sep + "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n" + sep +
                "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n");
  const std::string diag = ros2msg_schema(type("tactile_msgs/msg/Diagnostics"), bare);
  EXPECT_NE(diag.find("uint64 rejected\ntactile_msgs/Counter[] counters\n" + sep +
                      "MSG: std_msgs/Header\n"
                      "builtin_interfaces/Time stamp\nstring frame_id\n" +
                      sep +
                      "MSG: builtin_interfaces/Time\n"
                      "int32 sec\nuint32 nanosec\n" +
                      sep + "MSG: tactile_msgs/Counter\nstring name\nuint64 value\n"),
            std::string::npos)
      << diag;
  EXPECT_EQ(ros2msg_schema(type("builtin_interfaces/msg/Time"), bare), "int32 sec\nuint32 nanosec\n");
  EXPECT_EQ(msg_definition(type("sensor_msgs/msg/Image"), bare),
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
            "uint32 step\nuint8[] data\n");
  EXPECT_EQ(ros2msg_schema_name(type("tactile_msgs::msg::dds_::ContactEvent_")), "tactile_msgs/msg/ContactEvent");
}

TEST(TypesysSchema, CommentsComeFromTheIdl) {
  const std::string s = ros2msg_schema(type("tactile_msgs/msg/DisplacementField"));
  EXPECT_EQ(s.find("# One marker displacement field of one tactile sensor"), 0u) << s;
  EXPECT_NE(s.find("# rows*cols values each, pixels.\nfloat32[] dx\nfloat32[] dy\n"), std::string::npos) << s;
  // Every non-comment, non-separator, non-empty line is "<type> <name>".
  std::size_t start = 0;
  while (start < s.size()) {
    const std::size_t end = s.find('\n', start);
    const std::string line = s.substr(start, end - start);
    start = end + 1;
    if (line.empty() || line[0] == '#' || line[0] == '=' || line.rfind("MSG: ", 0) == 0) continue;
    EXPECT_EQ(std::count(line.begin(), line.end(), ' '), 1) << line;
  }
}

TEST(TypesysJson, Float32AsShortestDecimal) {
  const StructType& t = type("tactile_msgs/msg/ContactEvent");
  Value v = Value::defaults(t);
  v["probabilities"][1] = static_cast<double>(0.1f);
  const auto j = to_json(v);
  EXPECT_EQ(j["probabilities"][1].dump(), "0.1");
  EXPECT_EQ(to_json(v, {.shortest_float32 = false})["probabilities"][1].dump(), "0.10000000149011612");
  // Either way the same float32 comes back.
  EXPECT_EQ(encode_cdr(t, from_json(t, j)), encode_cdr(t, v));
}
