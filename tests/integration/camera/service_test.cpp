// The camera service in-process over DDS: stamps and frame ids, several sensors, diagnostics with the
// frame counters, and STALE/ERROR for a camera that stops delivering frames, with recovery.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/services/camera.hpp"

using namespace tactile;
namespace tdds = tactile::dds;
using namespace tactile::camera;

namespace {

tdds::ParticipantOptions options() {
  tdds::ParticipantOptions o;
  o.name = "camera-test";
  return o;
}

/// A camera the test can stall and break.
class ControlledSource : public FrameSource {
 public:
  ReadStatus read(CapturedFrame& out) override {
    if (failing) return ReadStatus::Failed;
    if (stalled) return ReadStatus::Again;
    out.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(static_cast<double>(n_++ % 255), 20, 30));
    return ReadStatus::Frame;
  }
  double rate_hz() const override { return 50.0; }
  cv::Size size() const override { return {64, 48}; }
  std::string encoding() const override { return "bgr8"; }
  std::string describe() const override { return "controlled test camera"; }
  std::string error() const override { return "device unplugged"; }
  std::atomic<bool> stalled{false};
  std::atomic<bool> failing{false};

 private:
  int n_ = 0;
};

struct Images {
  std::mutex mutex;
  std::vector<sensor_msgs::msg::Image> msgs;
  size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return msgs.size();
  }
};

struct DiagLog {
  std::mutex mutex;
  std::vector<tactile_msgs::msg::Diagnostics> msgs;
  /// Levels seen for a sensor, in order, without repeats.
  std::vector<int> levels(const std::string& sensor) {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<int> out;
    for (const auto& m : msgs) {
      if (m.sensor() != sensor) continue;
      if (out.empty() || out.back() != m.level()) out.push_back(m.level());
    }
    return out;
  }
  std::optional<tactile_msgs::msg::Diagnostics> last(const std::string& sensor) {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = msgs.rbegin(); it != msgs.rend(); ++it) {
      if (it->sensor() == sensor) return *it;
    }
    return std::nullopt;
  }
};

bool wait_for(const std::function<bool()>& done, int seconds = 20) {
  for (int i = 0; i < seconds * 100; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

uint64_t counter(const tactile_msgs::msg::Diagnostics& d, const std::string& name) {
  for (const auto& c : d.counters()) {
    if (c.name() == name) return c.value();
  }
  return UINT64_MAX;
}

}  // namespace

TEST(CameraService, TwoSensorsStampsFrameIdsAndDiagnostics) {
  tdds::Participant p(options());
  Images left, right;
  DiagLog diag;
  auto keep = [](Images& into) {
    return [&into](const sensor_msgs::msg::Image& m, const tdds::ReceiveInfo&) {
      std::lock_guard<std::mutex> lock(into.mutex);
      into.msgs.push_back(m);
    };
  };
  tdds::Subscriber<sensor_msgs::msg::Image> sl(p, "tactile/left/image_raw", tdds::qos(tdds::QosPreset::Sensor), keep(left));
  tdds::Subscriber<sensor_msgs::msg::Image> sr(p, "tactile/right/image_raw", tdds::qos(tdds::QosPreset::Sensor), keep(right));
  tdds::Subscriber<tactile_msgs::msg::Diagnostics> sd(
      p, "diagnostics", tdds::qos(tdds::QosPreset::Reliable), [&](const auto& m, const tdds::ReceiveInfo&) {
        std::lock_guard<std::mutex> lock(diag.mutex);
        diag.msgs.push_back(m);
      });

  std::vector<SensorSource> sensors;
  sensors.push_back({"left", open_source(parse_source("sim:stable,size=320x240,seed=2"))});
  sensors.push_back({"right", std::make_unique<ControlledSource>()});
  ServiceOptions o;
  o.diagnostics_period = std::chrono::milliseconds(200);
  CameraService service(p, std::move(sensors), o);
  const int64_t before = to_nanoseconds(now_stamp());
  service.start();
  ASSERT_TRUE(wait_for([&] { return left.size() >= 10 && right.size() >= 10; }));
  ASSERT_TRUE(wait_for([&] {
    auto d = diag.last("left");
    return d && counter(*d, "frames") >= 5 && d->output_rate_hz() > 0;
  }));
  service.stop();

  std::lock_guard<std::mutex> l1(left.mutex);
  const auto& a = left.msgs.front();
  EXPECT_EQ(a.header().frame_id(), "left_optical");
  EXPECT_EQ(a.encoding(), "bgr8");
  EXPECT_EQ(a.width(), 320u);
  EXPECT_EQ(a.height(), 240u);
  int64_t prev = before - 1;
  for (const auto& m : left.msgs) {
    const int64_t t = to_nanoseconds(tdds::from_msg(m.header().stamp()));
    EXPECT_GT(t, prev);  // capture stamps: after the start, strictly increasing
    prev = t;
  }
  EXPECT_LE(prev, to_nanoseconds(now_stamp()));
  std::lock_guard<std::mutex> l2(right.mutex);
  EXPECT_EQ(right.msgs.front().header().frame_id(), "right_optical");
  EXPECT_EQ(right.msgs.front().width(), 64u);
  const auto d = diag.last("left");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->process(), "camera");
  EXPECT_NE(counter(*d, "dropped_frames"), UINT64_MAX);
  EXPECT_NE(counter(*d, "late_frames"), UINT64_MAX);
  EXPECT_EQ(d->level(), 0) << d->message();
}

TEST(CameraService, StalledCameraGoesStaleFailingGoesErrorBothRecover) {
  tdds::Participant p(options());
  DiagLog diag;
  Images images;
  tdds::Subscriber<tactile_msgs::msg::Diagnostics> sd(
      p, "diagnostics", tdds::qos(tdds::QosPreset::Reliable), [&](const auto& m, const tdds::ReceiveInfo&) {
        std::lock_guard<std::mutex> lock(diag.mutex);
        diag.msgs.push_back(m);
      });
  tdds::Subscriber<sensor_msgs::msg::Image> si(p, "tactile/cam/image_raw", tdds::qos(tdds::QosPreset::Sensor),
                                              [&](const auto& m, const tdds::ReceiveInfo&) {
                                                std::lock_guard<std::mutex> lock(images.mutex);
                                                images.msgs.push_back(m);
                                              });
  auto src = std::make_unique<ControlledSource>();
  ControlledSource* cam = src.get();
  std::vector<SensorSource> sensors;
  sensors.push_back({"cam", std::move(src)});
  ServiceOptions o;
  o.diagnostics_period = std::chrono::milliseconds(100);
  o.stale_after = std::chrono::milliseconds(300);
  CameraService service(p, std::move(sensors), o);
  service.start();
  auto level_is = [&](int level) {
    return wait_for([&] {
      auto d = diag.last("cam");
      return d && d->level() == level;
    });
  };
  ASSERT_TRUE(wait_for([&] { return images.size() >= 5; }));
  ASSERT_TRUE(level_is(0));
  cam->stalled = true;
  ASSERT_TRUE(level_is(3)) << "no STALE while the camera delivers nothing";
  EXPECT_NE(diag.last("cam")->message().find("no frame for more than"), std::string::npos);
  cam->stalled = false;
  ASSERT_TRUE(level_is(0)) << "no recovery when frames return";
  cam->failing = true;
  ASSERT_TRUE(level_is(2)) << "no ERROR while the source fails";
  EXPECT_NE(diag.last("cam")->message().find("device unplugged"), std::string::npos);
  cam->failing = false;
  ASSERT_TRUE(level_is(0));
  const size_t n = images.size();
  ASSERT_TRUE(wait_for([&] { return images.size() > n + 3; }));
  service.stop();
  const auto levels = diag.levels("cam");
  EXPECT_GE(levels.size(), 5u);
  EXPECT_GE(counter(*diag.last("cam"), "source_failures"), 1u);
}

TEST(CameraService, RejectsDuplicateAndBadSensorNames) {
  tdds::Participant p(options());
  std::vector<SensorSource> dup;
  dup.push_back({"a", std::make_unique<ControlledSource>()});
  dup.push_back({"a", std::make_unique<ControlledSource>()});
  EXPECT_THROW(CameraService(p, std::move(dup)), InvalidInput);
  std::vector<SensorSource> bad;
  bad.push_back({"no/slash", std::make_unique<ControlledSource>()});
  EXPECT_THROW(CameraService(p, std::move(bad)), InvalidInput);
  EXPECT_THROW(CameraService(p, {}), InvalidInput);
}
