// Byte-exact comparison with the Fast DDS 2.9 generated code (fastddsgen -typeros2, Fast CDR 1.0): bytes
// encoded by typesys are deserialized by the generated PubSubType and serialized again by Fast CDR; the
// result must be the same bytes, for every type, both endiannesses, many random values (odd and even
// string lengths, empty and non-empty sequences, arrays, integer extremes). Fast DDS bytes are also
// decoded by typesys and compared field by field for hand-set values.
#include <gtest/gtest.h>

#include <map>

#include "builtin_interfaces/msg/TimePubSubTypes.h"
#include "fastdds_codec.hpp"
#include "random_value.hpp"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "std_msgs/msg/HeaderPubSubTypes.h"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile_msgs/msg/CommandPubSubTypes.h"
#include "tactile_msgs/msg/ContactEventPubSubTypes.h"
#include "tactile_msgs/msg/ContactForecastPubSubTypes.h"
#include "tactile_msgs/msg/ContactStatePubSubTypes.h"
#include "tactile_msgs/msg/CounterPubSubTypes.h"
#include "tactile_msgs/msg/DiagnosticsPubSubTypes.h"
#include "tactile_msgs/msg/DisplacementFieldPubSubTypes.h"
#include "tactile_msgs/msg/GripperCommandPubSubTypes.h"
#include "tactile_msgs/msg/OrchestratorStatePubSubTypes.h"
#include "tactile_msgs/msg/GripperStatePubSubTypes.h"
#include "tactile_msgs/msg/PredictedFieldsPubSubTypes.h"

using namespace tactile::typesys;
using namespace tactile::typesys::test;

namespace {

const std::map<std::string, FastCodec>& codecs() {
  static const std::map<std::string, FastCodec> table = {
      {"builtin_interfaces/msg/Time", codec<builtin_interfaces::msg::Time, builtin_interfaces::msg::TimePubSubType>()},
      {"std_msgs/msg/Header", codec<std_msgs::msg::Header, std_msgs::msg::HeaderPubSubType>()},
      {"sensor_msgs/msg/Image", codec<sensor_msgs::msg::Image, sensor_msgs::msg::ImagePubSubType>()},
      {"sensor_msgs/msg/CompressedImage",
       codec<sensor_msgs::msg::CompressedImage, sensor_msgs::msg::CompressedImagePubSubType>()},
      {"tactile_msgs/msg/Command", codec<tactile_msgs::msg::Command, tactile_msgs::msg::CommandPubSubType>()},
      {"tactile_msgs/msg/OrchestratorState",
       codec<tactile_msgs::msg::OrchestratorState, tactile_msgs::msg::OrchestratorStatePubSubType>()},
      {"tactile_msgs/msg/ContactEvent",
       codec<tactile_msgs::msg::ContactEvent, tactile_msgs::msg::ContactEventPubSubType>()},
      {"tactile_msgs/msg/ContactForecast",
       codec<tactile_msgs::msg::ContactForecast, tactile_msgs::msg::ContactForecastPubSubType>()},
      {"tactile_msgs/msg/ContactState",
       codec<tactile_msgs::msg::ContactState, tactile_msgs::msg::ContactStatePubSubType>()},
      {"tactile_msgs/msg/Counter", codec<tactile_msgs::msg::Counter, tactile_msgs::msg::CounterPubSubType>()},
      {"tactile_msgs/msg/Diagnostics",
       codec<tactile_msgs::msg::Diagnostics, tactile_msgs::msg::DiagnosticsPubSubType>()},
      {"tactile_msgs/msg/DisplacementField",
       codec<tactile_msgs::msg::DisplacementField, tactile_msgs::msg::DisplacementFieldPubSubType>()},
      {"tactile_msgs/msg/GripperCommand",
       codec<tactile_msgs::msg::GripperCommand, tactile_msgs::msg::GripperCommandPubSubType>()},
      {"tactile_msgs/msg/GripperState",
       codec<tactile_msgs::msg::GripperState, tactile_msgs::msg::GripperStatePubSubType>()},
      {"tactile_msgs/msg/PredictedFields",
       codec<tactile_msgs::msg::PredictedFields, tactile_msgs::msg::PredictedFieldsPubSubType>()},
  };
  return table;
}

}  // namespace

TEST(TypesysFastdds, EveryTypeHasAGeneratedCodecWithTheSameWireName) {
  for (const StructType* t : TypeRegistry::builtin().types()) {
    auto it = codecs().find(t->ros_name());
    ASSERT_NE(it, codecs().end()) << "no Fast DDS codec in this test for " << t->ros_name();
    EXPECT_EQ(it->second.registered_name, t->dds_name());
  }
  EXPECT_EQ(codecs().size(), TypeRegistry::builtin().types().size());
}

TEST(TypesysFastdds, BytesAreIdenticalToFastCdrForRandomValues) {
  test::RandomValues rnd(2026);
  std::size_t compared = 0;
  for (const StructType* t : TypeRegistry::builtin().types()) {
    const FastCodec& c = codecs().at(t->ros_name());
    for (int i = 0; i < 200; ++i) {
      const Value v = rnd.of(*t);
      for (bool big : {false, true}) {
        const Bytes ours = encode_cdr(*t, v, {big ? Endian::kBig : Endian::kLittle});
        const Bytes theirs = c.reserialize(ours, big);
        ASSERT_EQ(ours, theirs) << t->ros_name() << (big ? " big" : " little") << " endian, value " << i;
        ASSERT_EQ(decode_cdr(*t, theirs), v);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 15u * 200u * 2u);
}

TEST(TypesysFastdds, FieldsSetInFastDdsDecodeToTheSameNames) {
  tactile_msgs::msg::DisplacementField f;
  f.header().stamp().sec(-5);
  f.header().stamp().nanosec(999999999u);
  f.header().frame_id("left_optical");
  f.sensor("left");
  f.frame_index(0x0102030405060708ull);
  f.rows(2);
  f.cols(3);
  f.grid_x_min(1.25f);
  f.grid_x_max(2.5f);
  f.grid_y_min(-3.0f);
  f.grid_y_max(4.0f);
  f.dx({0.f, 1.f, 2.f, 3.f, 4.f, 5.5f});
  f.dy({});
  f.markers_tracked(7);
  f.markers_filled(8);
  f.markers_expected(9);
  tactile_msgs::msg::DisplacementFieldPubSubType pst;
  for (bool big : {false, true}) {
    const Bytes b = serialize_fast(f, pst.getSerializedSizeProvider(&f)(), big);
    const StructType& t = TypeRegistry::builtin().at("tactile_msgs/msg/DisplacementField");
    const Value v = decode_cdr(t, b);
    EXPECT_EQ(v.at_path("header.stamp.sec").as_int(), -5);
    EXPECT_EQ(v.at_path("header.stamp.nanosec").as_uint(), 999999999u);
    EXPECT_EQ(v.at_path("header.frame_id").as_string(), "left_optical");
    EXPECT_EQ(v["sensor"].as_string(), "left");
    EXPECT_EQ(v["frame_index"].as_uint(), 0x0102030405060708ull);
    EXPECT_EQ(v["rows"].as_uint(), 2u);
    EXPECT_EQ(v["cols"].as_uint(), 3u);
    EXPECT_EQ(v["grid_x_min"].as_float(), 1.25);
    EXPECT_EQ(v["grid_y_min"].as_float(), -3.0);
    EXPECT_EQ(v["dx"].size(), 6u);
    EXPECT_EQ(v.at_path("dx[5]").as_float(), 5.5);
    EXPECT_EQ(v["dy"].size(), 0u);
    EXPECT_EQ(v["markers_expected"].as_uint(), 9u);
  }

  tactile_msgs::msg::Diagnostics d;
  d.process("p");
  d.level(2);
  d.rejected(12);
  tactile_msgs::msg::Counter c1, c2;
  c1.name("bad_shape");
  c1.value(3);
  c2.name("nan");
  c2.value(18446744073709551615ull);
  d.counters({c1, c2});
  tactile_msgs::msg::DiagnosticsPubSubType dpst;
  const Value dv = decode_cdr(TypeRegistry::builtin().at("tactile_msgs/msg/Diagnostics"),
                              serialize_fast(d, dpst.getSerializedSizeProvider(&d)(), false));
  EXPECT_EQ(dv["process"].as_string(), "p");
  EXPECT_EQ(dv["level"].as_uint(), 2u);
  EXPECT_EQ(dv["rejected"].as_uint(), 12u);
  EXPECT_EQ(dv.at_path("counters[1].name").as_string(), "nan");
  EXPECT_EQ(dv.at_path("counters[1].value").as_uint(), 18446744073709551615ull);

  tactile_msgs::msg::ContactEvent e;
  e.class_id(5);
  e.class_name("making_contact");
  e.probabilities({0.f, 0.f, 0.f, 0.f, 0.1f, 0.8f, 0.1f});
  e.window_end().sec(3);
  e.model_name("lstm-v1");
  tactile_msgs::msg::ContactEventPubSubType epst;
  const Value ev = decode_cdr(TypeRegistry::builtin().at("tactile_msgs/msg/ContactEvent"),
                              serialize_fast(e, epst.getSerializedSizeProvider(&e)(), false));
  EXPECT_EQ(ev["class_id"].as_uint(), 5u);
  EXPECT_EQ(ev["class_name"].as_string(), "making_contact");
  EXPECT_EQ(ev.at_path("probabilities[5]").as_float(), static_cast<double>(0.8f));
  EXPECT_EQ(ev.at_path("window_end.sec").as_int(), 3);
  EXPECT_EQ(ev["model_name"].as_string(), "lstm-v1");
}
