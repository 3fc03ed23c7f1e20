// Naming conventions, validation and conversions of the DDS layer, without any network traffic.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/generic.hpp"
#include "tactile/dds/naming.hpp"
#include "tactile/dds/validate.hpp"
#include "tactile/rawdds/typed.hpp"

using namespace tactile;
namespace td = tactile::dds;

TEST(Naming, RosTopicsGetTheRtPrefix) {
  EXPECT_EQ(td::ros_topic("tactile/left/events"), "rt/tactile/left/events");
  EXPECT_EQ(td::ros_topic("/gripper/state"), "rt/gripper/state");
  EXPECT_EQ(td::strip_ros_prefix("rt/tactile/left/events"), "tactile/left/events");
  EXPECT_EQ(td::sensor_topic("left", "displacement"), "tactile/left/displacement");
  EXPECT_THROW(td::ros_topic(""), InvalidInput);
  EXPECT_THROW(td::ros_topic("a//b"), InvalidInput);
  EXPECT_THROW(td::ros_topic("a/b/"), InvalidInput);
  EXPECT_THROW(td::ros_topic("a/3b"), InvalidInput);
  EXPECT_THROW(td::ros_topic("a b"), InvalidInput);
  EXPECT_THROW(td::sensor_namespace("left/right"), InvalidInput);
}

TEST(Naming, TypeNamesFollowRos2) {
  EXPECT_EQ(td::dds_type_name("tactile_msgs/msg/ContactEvent"), "tactile_msgs::msg::dds_::ContactEvent_");
  EXPECT_EQ(td::ros_type_name("sensor_msgs::msg::dds_::Image_"), "sensor_msgs/msg/Image");
  EXPECT_EQ(td::ros_type_name("SomethingElse"), "SomethingElse");
  EXPECT_THROW(td::dds_type_name("Image"), InvalidInput);
}

TEST(Naming, EveryTypeHasTheSameWireNameInBothVendorsAndTheTypeSystem) {
  const auto& reg = typesys::TypeRegistry::builtin();
  const auto types = td::generic_types();
  EXPECT_EQ(types.size(), rawdds::known_ros_types().size());
  for (const auto& ros : types) {
    SCOPED_TRACE(ros);
    const std::string wire = td::dds_type_name(ros);
    EXPECT_EQ(td::make_topic_data_type(ros)->getName(), wire);  // fastddsgen -typeros2
    ASSERT_NE(rawdds::ros_descriptor(ros), nullptr);
    EXPECT_EQ(std::string(rawdds::ros_descriptor(ros)->m_typename), wire);  // Cyclone, renamed at run time
    ASSERT_NE(reg.find(ros), nullptr);
    EXPECT_EQ(reg.at(ros).dds_name(), wire);
  }
}

TEST(Naming, DomainFromEnvironmentIsValidated) {
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(td::domain_from_environment(), 42);
  setenv("ROS_DOMAIN_ID", "abc", 1);
  EXPECT_THROW(td::domain_from_environment(), InvalidInput);
  setenv("ROS_DOMAIN_ID", "300", 1);
  EXPECT_THROW(td::domain_from_environment(), InvalidInput);
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(td::domain_from_environment(), 0);
}

namespace {
tactile_msgs::msg::DisplacementField good_field() {
  Field f(30, 30);
  f.x(3, 4) = 1.5f;
  return td::to_msg(f, td::FieldMeta{.sensor = "left", .markers_tracked = 170, .markers_expected = 180});
}
}  // namespace

TEST(Validate, DisplacementFieldInvariants) {
  auto m = good_field();
  EXPECT_FALSE(td::validate(m));
  auto short_dx = m;
  short_dx.dx().pop_back();
  ASSERT_TRUE(td::validate(short_dx));
  EXPECT_NE(td::validate(short_dx)->find("dx has 899 values"), std::string::npos);
  auto nan = m;
  nan.dy()[7] = std::nanf("");
  EXPECT_NE(td::validate(nan)->find("dy[7] is not finite"), std::string::npos);
  auto empty = m;
  empty.rows(0);
  EXPECT_TRUE(td::validate(empty));
  auto stamp = m;
  stamp.header().stamp().nanosec(1'500'000'000u);
  EXPECT_TRUE(td::validate(stamp));
  auto markers = m;
  markers.markers_tracked(500);
  EXPECT_TRUE(td::validate(markers));
  EXPECT_THROW(td::from_msg(short_dx), InvalidInput);
}

TEST(Validate, EventsAndCommands) {
  tactile_msgs::msg::ContactEvent e;
  e.class_id(3);
  e.probabilities({0, 0, 0, 1, 0, 0, 0});
  EXPECT_FALSE(td::validate(e));
  e.class_id(7);
  EXPECT_TRUE(td::validate(e));
  e.class_id(3);
  e.probabilities({0.5f, 0.5f, 0.5f, 0, 0, 0, 0});
  EXPECT_TRUE(td::validate(e));
  tactile_msgs::msg::GripperCommand c;
  c.opening_m(0.05f);
  c.speed_mps(0.02f);
  c.force_n(10);
  EXPECT_FALSE(td::validate(c));
  c.force_n(std::nanf(""));
  EXPECT_TRUE(td::validate(c));
  c.force_n(10);
  c.mode(9);
  EXPECT_TRUE(td::validate(c));
}

TEST(Validate, Images) {
  sensor_msgs::msg::Image m = td::to_msg(cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)), Stamp{1, 2}, "cam");
  EXPECT_FALSE(td::validate(m));
  EXPECT_EQ(m.step(), 18u);
  cv::Mat v = td::view_image(m);
  EXPECT_EQ(v.at<cv::Vec3b>(3, 5), cv::Vec3b(1, 2, 3));
  auto bad = m;
  bad.data().pop_back();
  EXPECT_THROW(td::view_image(bad), InvalidInput);
  bad = m;
  bad.encoding("yuv422");
  EXPECT_TRUE(td::validate(bad));
  bad = m;
  bad.width(0);
  EXPECT_TRUE(td::validate(bad));
  auto rgb = m;
  rgb.encoding("rgb8");
  EXPECT_EQ(td::view_image(rgb).at<cv::Vec3b>(0, 0), cv::Vec3b(3, 2, 1));
}

TEST(Convert, FieldRoundTrip) {
  Field f(30, 30);
  for (size_t i = 0; i < f.size(); ++i) {
    f.dx[i] = static_cast<float>(i) * 0.01f;
    f.dy[i] = -static_cast<float>(i) * 0.02f;
  }
  f.bounds = GridBounds{46, 594, 74, 406};
  const auto m = td::to_msg(f, td::FieldMeta{.sensor = "s", .stamp = Stamp{5, 6}, .frame_index = 9});
  EXPECT_EQ(td::from_msg(m), f);
  EXPECT_EQ(td::meta_from_msg(m).frame_index, 9u);
  EXPECT_EQ(td::meta_from_msg(m).stamp, (Stamp{5, 6}));
}

TEST(Generic, FastDdsAndTheTypeSystemSerializeIdentically) {
  // The same fixture encoded by the dynamic CDR code and re-serialized by the generated Fast DDS type.
  for (const auto& ros : td::generic_types()) {
    SCOPED_TRACE(ros);
    const auto& st = typesys::TypeRegistry::builtin().at(ros);
    const auto bytes = typesys::encode_cdr(st, test::make_fixture(st, 3));
    auto type = td::make_topic_data_type(ros);
    void* data = type->createData();
    eprosima::fastrtps::rtps::SerializedPayload_t in(static_cast<uint32_t>(bytes.size()));
    std::memcpy(in.data, bytes.data(), bytes.size());
    in.length = static_cast<uint32_t>(bytes.size());
    ASSERT_TRUE(type->deserialize(&in, data));
    eprosima::fastrtps::rtps::SerializedPayload_t out(type->getSerializedSizeProvider(data)());
    ASSERT_TRUE(type->serialize(data, &out));
    type->deleteData(data);
    ASSERT_EQ(typesys::decode_cdr(st, std::span<const uint8_t>(out.data, out.length)), typesys::decode_cdr(st, bytes));
  }
}
