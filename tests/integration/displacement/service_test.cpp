// The displacement service on DDS (in one process, private domain): simulated images in, fields out, bad
// frames counted, re-reference by command, STALE diagnostics for a sensor whose camera sends nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "tactile/dds/convert.hpp"
#include "tactile/dds/naming.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/dds/qos.hpp"
#include "tactile/services/displacement.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/profile.hpp"

using namespace tactile;
using namespace std::chrono_literals;
namespace td = tactile::dds;

namespace {
template <class F>
bool wait_until(F f, std::chrono::milliseconds timeout = 10s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}
}  // namespace

TEST(DisplacementService, ImagesInFieldsOutCommandsAndDiagnostics) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::fv320();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  const auto ep = gen.generate(EventClass::TranslationalSlip, 42);

  td::ParticipantOptions po;
  po.name = "displacement-test";
  td::Participant p(po);
  services::DisplacementConfig c;
  c.sensors = {"a", "b"};
  c.hsv_rate_hz = 1000;  // every frame, to see it
  c.stale_after_s = 0.5;
  c.diagnostics_period = 100ms;
  c.profile = tracking::load_profile("fingervision-sim-320");  // as deployed: no calibration on the first frames
  services::DisplacementService service(p, c);

  std::mutex m;
  std::vector<tactile_msgs::msg::DisplacementField> fields;
  std::atomic<int> hsv{0};
  std::vector<tactile_msgs::msg::Diagnostics> diags;
  td::Subscriber<tactile_msgs::msg::DisplacementField> field_sub(p, td::sensor_topic("a", "displacement"),
                                                                 td::qos(td::QosPreset::Sensor),
                                                                 [&](const auto& f, const td::ReceiveInfo&) {
                                                                   std::lock_guard<std::mutex> lock(m);
                                                                   fields.push_back(f);
                                                                 });
  td::Subscriber<sensor_msgs::msg::Image> hsv_sub(p, td::sensor_topic("a", "displacement/hsv"),
                                                  td::qos(td::QosPreset::Sensor),
                                                  [&](const auto&, const td::ReceiveInfo&) { ++hsv; });
  td::Subscriber<tactile_msgs::msg::Diagnostics> diag_sub(p, "diagnostics", td::qos(td::QosPreset::Reliable),
                                                          [&](const auto& d, const td::ReceiveInfo&) {
                                                            std::lock_guard<std::mutex> lock(m);
                                                            diags.push_back(d);
                                                          });
  td::Publisher<sensor_msgs::msg::Image> image_pub(p, td::sensor_topic("a", "image_raw"),
                                                   td::qos(td::QosPreset::Sensor));
  td::Publisher<tactile_msgs::msg::Command> cmd_pub(p, "command", td::qos(td::QosPreset::Reliable));
  ASSERT_TRUE(wait_until([&] { return image_pub.matched() > 0 && field_sub.matched() > 0 && cmd_pub.matched() > 0; }));

  std::vector<Stamp> stamps;
  auto send = [&](const cv::Mat& img) {
    const Stamp s = now_stamp();
    stamps.push_back(s);
    image_pub.publish(td::to_msg(img, s, "cam_a"));
    std::this_thread::sleep_for(15ms);  // best effort: do not overrun the reader's history
  };
  for (size_t i = 0; i < 30; ++i) send(ep.images[i]);
  ASSERT_TRUE(wait_until([&] { return service.counters("a").frames >= 30; })) << service.counters("a").frames;
  {
    const auto k = service.counters("a");
    EXPECT_GE(k.fields, 20u);  // the reference frames give no field
    EXPECT_GT(k.expected, 100u);
    EXPECT_GE(k.tracked, k.expected - 10);
  }
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return fields.size() >= 15;
  }));
  {
    std::lock_guard<std::mutex> lock(m);
    const auto meta = td::meta_from_msg(fields.back());
    EXPECT_EQ(meta.sensor, "a");
    EXPECT_EQ(meta.frame_id, "cam_a");
    EXPECT_GT(meta.markers_expected, 100u);
    const Field f = td::from_msg(fields.back());
    EXPECT_EQ(f.rows, 30);
    bool stamp_known = false;
    for (const auto& s : stamps) stamp_known = stamp_known || s == meta.stamp;
    EXPECT_TRUE(stamp_known) << "the field carries its image's stamp";
  }
  EXPECT_GT(hsv.load(), 0);

  // A frame of another size: bad input, counted, nothing published for it; then good frames again.
  const uint64_t fields_before = service.counters("a").fields;
  send(cv::Mat(48, 64, CV_8UC1, cv::Scalar(100)));
  ASSERT_TRUE(wait_until([&] { return service.counters("a").bad_input >= 1; }));
  EXPECT_EQ(service.counters("a").fields, fields_before);
  for (size_t i = 30; i < 35; ++i) send(ep.images[i]);
  ASSERT_TRUE(wait_until([&] { return service.counters("a").fields >= fields_before + 5; }));
  EXPECT_EQ(service.counters("a").status, tracking::TrackingStatus::Ok);

  // Re-reference by command: the next frames take the reference (no fields but for the last), then fields
  // resume.
  tactile_msgs::msg::Command cmd;
  cmd.target("displacement");
  cmd.sensor("a");
  cmd.verb("rereference");
  cmd_pub.publish(cmd);
  ASSERT_TRUE(wait_until([&] { return service.counters("a").rereferences == 1; }));
  ASSERT_TRUE(wait_until([&] { return service.counters("a").frames >= 36; }));  // 30 + 1 bad + 5, all done
  EXPECT_EQ(service.counters("b").rereferences, 0u);
  const uint64_t f0 = service.counters("a").fields;
  for (size_t i = 35; i < 45; ++i) send(ep.images[i]);
  ASSERT_TRUE(wait_until([&] { return service.counters("a").frames >= 46; }));
  const auto ref_frames = static_cast<uint64_t>(c.pipeline.tracker.reference.frames);
  ASSERT_LT(ref_frames, 10u);
  // The frame completing the reference gives a field, and so do the frames after it.
  EXPECT_LE(service.counters("a").fields, f0 + 10 - ref_frames + 1);
  EXPECT_GE(service.counters("a").fields, f0 + 10 - ref_frames - 1);
  for (size_t i = 45; i < 50; ++i) send(ep.images[i]);
  ASSERT_TRUE(wait_until([&] { return service.counters("a").fields >= f0 + 3; }));
  ASSERT_TRUE(wait_until([&] { return service.counters("a").frames >= 51; }));

  // The whole image shifted by half a marker spacing from one frame to the next (a knocked camera): a jump,
  // reported and counted, no field published for it.
  {
    const auto k = service.counters("a");
    EXPECT_GT(k.reference_markers, 100u);
    EXPECT_GT(k.reference_coverage_permille, 500u);
    EXPECT_FALSE(k.reference_poor);
    cv::Mat shifted;
    const cv::Mat t = (cv::Mat_<double>(2, 3) << 1, 0, 9, 0, 1, 0);
    cv::warpAffine(ep.images[50], shifted, t, ep.images[50].size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    send(shifted);
    ASSERT_TRUE(wait_until([&] { return service.counters("a").frames >= 52; }));
    const auto after = service.counters("a");
    EXPECT_TRUE(after.status == tracking::TrackingStatus::Jump ||
                after.status == tracking::TrackingStatus::Implausible)
        << tracking::status_name(after.status);
    EXPECT_EQ(after.jumps + after.implausible, k.jumps + k.implausible + 1);
    EXPECT_EQ(after.fields, k.fields);
  }

  // Sensor b never got an image: STALE; sensor a reports its marker counts.
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    bool b_stale = false, a_counts = false;
    for (const auto& d : diags) {
      if (d.process() == "displacement" && d.sensor() == "b" && d.level() == 3) b_stale = true;
      if (d.process() == "displacement" && d.sensor() == "a") {
        for (const auto& k : d.counters()) {
          a_counts = a_counts || (k.name() == "reference_markers" && k.value() > 100);
        }
      }
    }
    return b_stale && a_counts;
  }));
}
