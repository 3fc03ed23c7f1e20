#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>

#include "tactile/core/error.hpp"
#include "tactile/services/camera_source.hpp"
#include "tactile/tracking/profile.hpp"

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::camera;

namespace {

fs::path tmp_dir(const std::string& name) {
  const char* base = std::getenv("TACTILE_TEST_TMP");
  fs::path p = fs::path(base ? base : "/tmp/tactile-camera-unit") / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ParseSource, SimWithClassesAndKeys) {
  const auto s = parse_source("sim:rolling+stable,seed=4,order=random,size=320x240,encoding=mono8", "--sensor left");
  EXPECT_EQ(s.kind, SourceKind::Sim);
  ASSERT_EQ(s.classes.size(), 2u);
  EXPECT_EQ(s.classes[0], EventClass::Rolling);
  EXPECT_EQ(s.classes[1], EventClass::Stable);
  EXPECT_TRUE(s.random_order);
  EXPECT_EQ(s.seed.value(), 4u);
  EXPECT_EQ(s.width.value(), 320);
  EXPECT_EQ(s.height.value(), 240);
  EXPECT_EQ(s.format.value(), PixelFormat::Mono8);
}

TEST(ParseSource, PlainSimIsAllClasses) {
  const auto s = parse_source("sim");
  EXPECT_EQ(s.kind, SourceKind::Sim);
  EXPECT_TRUE(s.classes.empty());
  EXPECT_EQ(parse_source("sim:all").classes.size(), 0u);
  EXPECT_EQ(parse_source("sim:0+6").classes.back(), EventClass::BreakingContact);
}

TEST(ParseSource, KindsAndGuesses) {
  EXPECT_EQ(parse_source("sim-live").kind, SourceKind::SimLive);
  auto v = parse_source("v4l2:/dev/video2,width=320,height=240,fps=60,fourcc=MJPG");
  EXPECT_EQ(v.kind, SourceKind::V4l2);
  EXPECT_EQ(v.path, "/dev/video2");
  EXPECT_EQ(v.width.value(), 320);
  EXPECT_DOUBLE_EQ(v.fps.value(), 60.0);
  EXPECT_EQ(v.fourcc, "MJPG");
  EXPECT_EQ(parse_source("/dev/video0").kind, SourceKind::V4l2);
  auto f = parse_source("video:/data/a,b.mp4,loop=1");
  EXPECT_EQ(f.kind, SourceKind::Video);
  EXPECT_EQ(f.path, "/data/a,b.mp4");  // a comma not followed by key= stays in the path
  EXPECT_TRUE(f.loop.value());
  EXPECT_EQ(parse_source("/x/y.AVI").kind, SourceKind::Video);
  const auto dir = tmp_dir("guess");
  EXPECT_EQ(parse_source(dir.string()).kind, SourceKind::Images);
  EXPECT_EQ(parse_source("images:" + dir.string() + ",fps=10").fps.value(), 10.0);
}

TEST(ParseSource, ErrorsNameTheBadPartAndOrigin) {
  EXPECT_NE(error_of([] { parse_source("sim:flying", "--sensor left"); }).find("'flying' is not a contact event class"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_source("sim:flying", "--sensor left"); }).find("--sensor left"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source("sim,loop=1"); }).find("unknown key 'loop' for a sim source"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source("sim,size=800x600"); }).find("640x480 or 320x240"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source("video:/x.mp4,fps=-3"); }).find("fps"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source("video:"); }).find("needs a path"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source("/no/such/thing"); }).find("cannot tell what source '/no/such/thing'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_source("sim,seed=abc"); }).find("'abc' is not an integer"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source("sim,object=teapot"); }).find("'teapot' is not an object"), std::string::npos);
  EXPECT_NE(error_of([] { parse_source(""); }).find("empty source"), std::string::npos);
}

TEST(ParseSource, ProfileGivesTheCameraSizeAndRateWhereTheSourceDoesNot) {
  // The shipped GelSight Mini profile: 320x240 at 25 frames/s.
  const auto p = tracking::load_profile("gelsight-mini");
  const auto v = parse_source("v4l2:/dev/video3,profile=gelsight-mini");
  EXPECT_EQ(v.profile, "gelsight-mini");
  ASSERT_TRUE(v.width && v.height);
  EXPECT_EQ(*v.width, p.model.image_size.width);
  EXPECT_EQ(*v.height, p.model.image_size.height);
  ASSERT_EQ(v.fps.has_value(), p.fps > 0);
  if (p.fps > 0) {
    EXPECT_DOUBLE_EQ(*v.fps, p.fps);
  }
  // The source's own keys win, in either order.
  const auto own = parse_source("v4l2:/dev/video3,width=640,height=480,profile=gelsight-mini,fps=60");
  EXPECT_EQ(*own.width, 640);
  EXPECT_EQ(*own.height, 480);
  EXPECT_DOUBLE_EQ(*own.fps, 60.0);
  // The simulator's profile on a sim source; a missing profile is named.
  const auto sim = parse_source("sim,profile=fingervision-sim-320");
  EXPECT_EQ(*sim.width, 320);
  EXPECT_EQ(*sim.height, 240);
  EXPECT_NE(error_of([] { parse_source("video:/x.mp4,profile=no-such-sensor"); }).find("no-such-sensor"),
            std::string::npos);
  EXPECT_EQ(*parse_source("sim-live,profile=fingervision-sim-640").width, 640);
}

TEST(ParseSensor, NameAndSource) {
  const auto s = parse_sensor("right=video:/data/x.mp4");
  EXPECT_EQ(s.name, "right");
  EXPECT_EQ(s.source.kind, SourceKind::Video);
  EXPECT_NE(error_of([] { parse_sensor("sim"); }).find("expected NAME=SOURCE"), std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor("9left=sim"); }).find("9left"), std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor("le ft=sim"); }).find("le ft"), std::string::npos);
}

TEST(ParseConfig, DefaultsAndSensors) {
  const auto c = parse_config(R"(
rate: 15
size: 320x240
encoding: mono8
as_fast_as_consumed: true
sensors:
  left: sim:making_contact
  right:
    source: video:/data/r.mp4
    loop: true
    fps: 10
)", "cams.yaml");
  EXPECT_DOUBLE_EQ(c.defaults.fps, 15.0);
  EXPECT_EQ(c.defaults.width, 320);
  EXPECT_EQ(c.defaults.format, PixelFormat::Mono8);
  EXPECT_TRUE(c.as_fast_as_consumed.value());
  ASSERT_EQ(c.sensors.size(), 2u);
  EXPECT_EQ(c.sensors[0].name, "left");
  EXPECT_EQ(c.sensors[0].source.classes.at(0), EventClass::MakingContact);
  EXPECT_EQ(c.sensors[1].source.path, "/data/r.mp4");
  EXPECT_TRUE(c.sensors[1].source.loop.value());
  EXPECT_DOUBLE_EQ(c.sensors[1].source.fps.value(), 10.0);
}

TEST(ParseConfig, Errors) {
  EXPECT_NE(error_of([] { parse_config("rate: 30\n", "c.yaml"); }).find("c.yaml: 'sensors' must map"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("sensors: {left: sim}\nspeed: 3\n", "c.yaml"); }).find("c.yaml: speed: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("sensors: {left: {loop: 1}}\n", "c.yaml"); }).find("needs 'source:'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("sensors: {left: {source: sim, loop: 1}}\n", "c.yaml"); })
                .find("c.yaml: sensors.left: unknown key 'loop'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("sensors: [a, b\n", "c.yaml"); }).find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of([] { load_config("/no/such/cams.yaml"); }).find("/no/such/cams.yaml"), std::string::npos);
}

TEST(OpenSource, SimRendersRequestedSizeAndEncoding) {
  auto src = open_source(parse_source("sim:making_contact,size=320x240,encoding=mono8,seed=3,episodes=1"));
  EXPECT_EQ(src->size(), cv::Size(320, 240));
  EXPECT_EQ(src->encoding(), "mono8");
  CapturedFrame f;
  int frames = 0, in_window = 0;
  ReadStatus st;
  while ((st = src->read(f)) == ReadStatus::Frame) {
    ++frames;
    EXPECT_EQ(f.image.type(), CV_8UC1);
    EXPECT_EQ(f.image.size(), cv::Size(320, 240));
    EXPECT_EQ(f.event_class, static_cast<int>(EventClass::MakingContact));
    in_window += f.in_window;
    ASSERT_LT(frames, 1000);
  }
  EXPECT_EQ(st, ReadStatus::Finished);
  EXPECT_EQ(frames, 60);  // 10 lead-in + 20 pre + 30 window
  EXPECT_EQ(in_window, 30);
}

TEST(OpenSource, SimCyclesClassesInOrder) {
  auto src = open_source(parse_source("sim:rolling+stable,size=320x240,episodes=3"));
  std::vector<int> classes;
  CapturedFrame f;
  while (src->read(f) == ReadStatus::Frame) {
    if (classes.empty() || classes.back() != f.event_class) classes.push_back(f.event_class);
  }
  EXPECT_EQ(classes, (std::vector<int>{2, 3, 2}));
}

TEST(OpenSource, SimLiveFollowsTheContact) {
  auto src = open_source(parse_source("sim-live,size=320x240,preset=clean"));
  EXPECT_TRUE(src->live());
  CapturedFrame a, b;
  ASSERT_EQ(src->read(a), ReadStatus::Frame);
  ASSERT_EQ(src->read(a), ReadStatus::Frame);
  sim::ContactState s;
  s.in_contact = true;
  s.normal_force_n = 15.f;
  s.slip_state = 1;
  s.object_name = "plastic_ball";
  src->set_contact(s);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(src->read(b), ReadStatus::Frame);
  EXPECT_GT(cv::norm(a.image, b.image, cv::NORM_L1), 0.0);
  sim::ContactState bad;
  bad.normal_force_n = -1.f;
  EXPECT_THROW(src->set_contact(bad), InvalidInput);
}

TEST(OpenSource, VideoFileNativeRateLoopAndEnd) {
  const auto dir = tmp_dir("video");
  const auto path = (dir / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {160, 120});
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 12; ++i) w.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(i * 20, 100, 50)));
  }
  auto src = open_source(parse_source("video:" + path));
  EXPECT_NEAR(src->rate_hz(), 25.0, 0.01);
  EXPECT_EQ(src->size(), cv::Size(160, 120));
  CapturedFrame f;
  int n = 0;
  while (src->read(f) == ReadStatus::Frame) ++n;
  EXPECT_EQ(n, 12);
  auto looped = open_source(parse_source("video:" + path + ",loop=1,encoding=mono8,size=80x60"));
  for (int i = 0; i < 30; ++i) {
    ASSERT_EQ(looped->read(f), ReadStatus::Frame) << i;
    EXPECT_EQ(f.image.type(), CV_8UC1);
    EXPECT_EQ(f.image.size(), cv::Size(80, 60));
  }
}

TEST(OpenSource, MissingOrUnreadableFilesAndDevicesAreClearErrors) {
  EXPECT_NE(error_of([] { open_source(parse_source("video:/no/such/clip.mp4", "--sensor left")); })
                .find("video file '/no/such/clip.mp4' does not exist"),
            std::string::npos);
  const auto dir = tmp_dir("bad");
  const auto junk = (dir / "junk.mp4").string();
  std::ofstream(junk) << "this is not a video";
  EXPECT_NE(error_of([&] { open_source(parse_source("video:" + junk)); }).find("is not a readable video"), std::string::npos);
  EXPECT_NE(error_of([] { open_source(parse_source("v4l2:/dev/video97", "--sensor left")); })
                .find("V4L2 device '/dev/video97' does not exist"),
            std::string::npos);
  EXPECT_THROW(open_source(parse_source("v4l2:/dev/video97")), IoError);
  EXPECT_NE(error_of([&] { open_source(parse_source("images:" + dir.string())); }).find("holds no .png/.jpg"),
            std::string::npos);
  EXPECT_NE(error_of([] { open_source(parse_source("images:/no/such/folder")); }).find("does not exist"), std::string::npos);
}

TEST(OpenSource, ImageFolderInNameOrderSkippingBadFiles) {
  const auto dir = tmp_dir("images");
  for (int i : {3, 1, 2}) {
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), cv::Mat(40, 50, CV_8UC1, cv::Scalar(i * 50)));
  }
  std::ofstream((dir / "f25.jpg").string()) << "broken";
  std::ofstream((dir / "notes.txt").string()) << "ignored";
  auto src = open_source(parse_source("images:" + dir.string() + ",encoding=bgr8"));
  std::vector<int> values;
  CapturedFrame f;
  while (src->read(f) == ReadStatus::Frame) {
    EXPECT_EQ(f.image.type(), CV_8UC3);
    values.push_back(f.image.at<cv::Vec3b>(0, 0)[0]);
  }
  EXPECT_EQ(values, (std::vector<int>{50, 100, 150}));
}
