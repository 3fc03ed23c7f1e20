// tactile-camera with a sim-live sensor reacts to a ContactState published by `tactile pub`: the markers
// the tracking pipeline follows on the received images stay at rest before the message and move after it.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/tracking/pipeline.hpp"

extern char** environ;
using namespace tactile;
namespace tdds = tactile::dds;

namespace {

class Process {
 public:
  explicit Process(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  bool running() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

std::string bin(const std::string& name) {
  const char* d = std::getenv("TACTILE_BIN_DIR");
  return std::string(d ? d : ".") + "/" + name;
}

bool wait_for(const std::function<bool()>& done, int seconds) {
  for (int i = 0; i < seconds * 50; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

}  // namespace

TEST(CameraLive, SimLiveReactsToAContactStateFromTactilePub) {
  Process camera({bin("tactile-camera"), "--sensor", "left=sim-live,size=320x240,preset=clean"});
  ASSERT_TRUE(camera.running());
  tdds::ParticipantOptions po;
  po.name = "camera-live-test";
  tdds::Participant p(po);
  tracking::Pipeline pipeline;
  std::mutex mutex;
  std::vector<float> mean_mag;  // per frame with a reference
  std::atomic<uint64_t> contact_states{0};
  tdds::Subscriber<sensor_msgs::msg::Image> images(
      p, "tactile/left/image_raw", tdds::qos(tdds::QosPreset::Sensor), [&](const auto& m, const tdds::ReceiveInfo&) {
        EXPECT_EQ(m.header().frame_id(), "left_optical");
        const auto r = pipeline.process(tdds::view_image(m));
        if (r.stats.status != tracking::TrackingStatus::Ok) return;
        double s = 0;
        for (size_t i = 0; i < r.field.size(); ++i) s += std::hypot(r.field.dx[i], r.field.dy[i]);
        std::lock_guard<std::mutex> lock(mutex);
        mean_mag.push_back(static_cast<float>(s / static_cast<double>(r.field.size())));
      });
  tdds::Subscriber<tactile_msgs::msg::Diagnostics> diag(
      p, "diagnostics", tdds::qos(tdds::QosPreset::Reliable), [&](const auto& m, const tdds::ReceiveInfo&) {
        if (m.sensor() != "left") return;
        for (const auto& c : m.counters()) {
          if (c.name() == "contact_states") contact_states = c.value();
        }
      });
  auto frames = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return mean_mag.size();
  };
  ASSERT_TRUE(wait_for([&] { return frames() >= 20; }, 40)) << "no tracked frames from the camera";
  float rest = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (float v : mean_mag) rest = std::max(rest, v);
  }
  EXPECT_LT(rest, 0.3f) << "the gel moved before any ContactState";
  EXPECT_EQ(contact_states.load(), 0u);

  Process pub({bin("tactile"), "pub", "tactile/left/contact_state", "tactile_msgs/msg/ContactState",
               "{sensor: left, in_contact: true, normal_force_n: 12.0, shear_x_n: 4.0, slip_state: 1, "
               "event_class: 3, object_name: plastic_ball, object_hardness: 0.75, friction: 0.7}",
               "--rate", "30", "--qos", "sensor"});
  ASSERT_TRUE(pub.running());
  const size_t before = frames();
  float pressed = 0;
  ASSERT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        for (size_t i = before; i < mean_mag.size(); ++i) pressed = std::max(pressed, mean_mag[i]);
        return pressed > 0.5f;
      },
      40))
      << "the markers did not move after the ContactState (largest mean |d| " << pressed << " px)";
  EXPECT_TRUE(wait_for([&] { return contact_states.load() > 0; }, 10)) << "diagnostics count no contact_states";
}
