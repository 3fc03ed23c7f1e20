// The composed tracker and the per-frame pipeline (tracker.hpp, pipeline.hpp) on synthetic frames: calibration and
// reference phases, fields of a contact, the statuses (covered, jump, implausible, bad input), profiles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "synth.hpp"
#include "tactile/core/error.hpp"
#include "tactile/tracking/calibrate.hpp"
#include "tactile/tracking/pipeline.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {

float largest(const Field& f) {
  float m = 0.f;
  for (size_t g = 0; g < f.size(); ++g) m = std::max(m, std::hypot(f.dx[g], f.dy[g]));
  return m;
}

// Frames of the scene at rest until the pipeline has a reference; the number used.
int settle(Pipeline& p, const synth::Scene& s, int limit = 30) {
  int f = 0;
  do {
    p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 100 + f));
    ++f;
  } while (f < limit && p.tracker().last_stats().status != TrackingStatus::Ok);
  return f;
}

}  // namespace

TEST(Pipeline, CalibratesTakesAReferenceAndMeasuresAContact) {
  for (cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)}) {
    synth::Scene s(size, 31);
    Pipeline p;
    FrameResult r = p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 1));
    EXPECT_EQ(r.stats.status, TrackingStatus::NoReference);
    EXPECT_NE(r.stats.message.find("calibrating"), std::string::npos) << r.stats.message;
    const int frames = settle(p, s);
    EXPECT_LE(frames, TrackerOptions{}.calibration_frames + ReferenceOptions{}.frames) << size;
    ASSERT_TRUE(p.tracker().has_reference());
    ASSERT_TRUE(p.tracker().model());
    EXPECT_GE(p.tracker().reference().size(), 170u) << size;
    EXPECT_FALSE(p.tracker().last_stats().reference.poor) << p.tracker().last_stats().reference.summary();
    // A twisting shear contact, growing over 15 frames.
    const float k = static_cast<float>(size.width) / 640.f;
    const cv::Point2f c(0.45f * static_cast<float>(size.width), 0.55f * static_cast<float>(size.height));
    double worst_rmse = 0;
    for (int f = 1; f <= 15; ++f) {
      const float a = static_cast<float>(f) / 15.f;
      const auto motion = synth::contact(c, 90.f * k, cv::Point2f(6.f * k * a, -3.f * k * a), 0.15f * a, 0.03f * a);
      r = p.process(s.render(motion, {2 * f, f}, 1.f, 0.6f, 2.f, 200 + f));
      ASSERT_EQ(r.stats.status, TrackingStatus::Ok) << r.stats.message;
      const GridSpec grid = GridSpec::from_bounds(r.field.bounds, r.field.rows, r.field.cols);
      worst_rmse = std::max(worst_rmse, synth::rmse(r.field, s.truth(motion, grid)));
    }
    std::printf("%dx%d contact: worst field RMSE %.3f px\n", size.width, size.height, worst_rmse);
    EXPECT_LT(worst_rmse, 0.35) << size;
  }
}

TEST(Pipeline, AReferenceCompletedByAdoptionIsReportedAsItStands) {
  // Half of the lattice hidden while the reference is taken (with the sensor's profile, as deployed): a poor
  // reference, flagged; once the hidden markers show, they are adopted and the quality reported follows.
  synth::Scene s({320, 240}, 31);
  const MarkerModel model = calibrate(std::vector<cv::Mat>{s.render(synth::none())}).model;
  PipelineOptions o;
  o.tracker.model = model;
  Pipeline p(o);
  std::vector<uint8_t> hidden(s.reference.size(), 0);
  for (size_t i = 0; i < hidden.size(); ++i) hidden[i] = s.reference[i].x < 150.f;
  FrameResult r;
  for (int f = 0; f < 10 && r.stats.status != TrackingStatus::Ok; ++f) {
    p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 300 + f, hidden), r);
  }
  ASSERT_EQ(r.stats.status, TrackingStatus::Ok) << r.stats.message;
  EXPECT_TRUE(r.stats.reference.poor) << r.stats.reference.summary();
  const int first = r.stats.reference.markers;
  for (int f = 0; f < 40; ++f) p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 400 + f), r);
  std::printf("reference %d, after 40 frames %s\n", first, r.stats.reference.summary().c_str());
  const int hidden_count = static_cast<int>(std::count(hidden.begin(), hidden.end(), 1));
  EXPECT_GE(r.stats.reference.markers, first + hidden_count / 2) << r.stats.reference.summary();
  EXPECT_FALSE(r.stats.reference.poor) << r.stats.reference.summary();
  EXPECT_EQ(r.stats.reference.markers, static_cast<int>(p.tracker().reference().size()));
}

TEST(Pipeline, ReportsCoveredJumpAndBadInputAndRecovers) {
  synth::Scene s({320, 240}, 32);
  Pipeline p;
  settle(p, s);
  ASSERT_TRUE(p.tracker().has_reference());
  const uint64_t version = p.tracker().reference_version();
  // Bad input: nothing changes.
  for (const cv::Mat& bad : {cv::Mat(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(1)), cv::Mat(120, 160, CV_8UC1)}) {
    const FrameResult r = p.process(bad);
    EXPECT_EQ(r.stats.status, TrackingStatus::BadInput);
    EXPECT_FALSE(r.stats.message.empty());
  }
  EXPECT_EQ(p.tracker().reference_version(), version);
  // Covered: a flat grey frame; the last field is held; the markers are found again.
  FrameResult r = p.process(cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)));
  EXPECT_EQ(r.stats.status, TrackingStatus::Covered);
  r = p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 5));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  EXPECT_GE(r.stats.tracked, static_cast<int>(0.95 * static_cast<double>(r.stats.expected)));
  // A jump of the whole marker set by half a spacing in one frame (the camera knocked): reported, then tracked on.
  const auto jumped = [](cv::Point2f) { return cv::Point2f(8.f, 0.f); };
  r = p.process(s.render(jumped, {}, 1.f, 0.6f, 2.f, 6));
  EXPECT_EQ(r.stats.status, TrackingStatus::Jump) << status_name(r.stats.status) << " " << r.stats.message;
  r = p.process(s.render(jumped, {}, 1.f, 0.6f, 2.f, 7));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  // A new reference on request.
  p.request_reference();
  settle(p, s);
  EXPECT_GT(p.tracker().reference_version(), version);
  EXPECT_LT(largest(p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 8)).field), 0.5f);
}

TEST(Pipeline, AnImplausibleFrameIsNoField) {
  // Every marker moved by up to half a spacing unlike its neighbours (a camera that delivers garbage): not Ok, and
  // the field held rather than made of it.
  synth::Scene s({320, 240}, 33, false);
  Pipeline p;
  settle(p, s);
  const FrameResult before = p.process(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 9));
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-9.f, 9.f);
  std::vector<cv::Point2f> noise(s.reference.size());
  for (auto& n : noise) n = {u(rng), u(rng)};
  const FrameResult r = p.process(s.render(synth::per_marker(s, noise), {}, 1.f, 0.6f, 2.f, 10));
  EXPECT_NE(r.stats.status, TrackingStatus::Ok) << r.stats.tracked << " tracked";
  EXPECT_LE(largest(r.field), largest(before.field) + 0.5f);
}

TEST(Pipeline, FieldsStayWithinWhatTheMarkersSupport) {
  // A few markers displaced strongly on one side of a sparse lattice: the spline would overshoot between them and
  // extrapolate beyond them; the field stays within the largest displacement measured.
  synth::Scene s({320, 240}, 34, false);
  PipelineOptions o;
  Pipeline p(o);
  std::vector<cv::Point2f> ref;
  for (size_t i = 0; i < s.reference.size(); i += 7) ref.push_back(s.reference[i]);
  p.tracker().set_reference(ref, {320, 240}, s.radius);
  std::vector<cv::Point2f> u(s.reference.size(), cv::Point2f(0, 0));
  for (size_t i = 0; i < s.reference.size(); ++i) {
    if (s.reference[i].x > 250.f) u[i] = {4.f, -4.f};
  }
  const FrameResult r = p.process(s.render(synth::per_marker(s, u), {}, 1.f, 0.6f, 2.f, 11));
  EXPECT_EQ(r.stats.status, TrackingStatus::Ok);
  EXPECT_LE(largest(r.field), std::hypot(4.f, 4.f) + 0.25f);
}

TEST(Pipeline, TakesAProfileOfAnotherSizeOfTheSameSensor) {
  synth::Scene small({320, 240}, 35), large({640, 480}, 35);
  SensorProfile prof;
  prof.name = "synthetic";
  prof.model = calibrate(std::vector<cv::Mat>{small.render(synth::none())}).model;
  PipelineOptions o;
  o.profile = prof;
  Pipeline p(o);
  const int frames = settle(p, large);
  EXPECT_LE(frames, ReferenceOptions{}.frames);  // no calibration: the profile's model, scaled
  ASSERT_TRUE(p.tracker().model());
  EXPECT_EQ(p.tracker().model()->image_size, cv::Size(640, 480));
  EXPECT_NEAR(p.tracker().model()->radius, 2 * prof.model.radius, 1e-3);
  EXPECT_GE(p.tracker().reference().size(), 170u);
  // Another aspect ratio is refused with a message that says so.
  Pipeline q(o);
  const FrameResult r = q.process(cv::Mat(240, 400, CV_8UC1, cv::Scalar(100)));
  EXPECT_EQ(r.stats.status, TrackingStatus::BadInput);
  EXPECT_NE(r.stats.message.find("aspect"), std::string::npos) << r.stats.message;
}

TEST(Tracker, OptionsAreValidated) {
  TrackerOptions o;
  o.reference.frames = 0;
  EXPECT_THROW(MarkerTracker{o}, InvalidInput);
  o = {};
  o.consistency.max_displacement_fraction = -1.f;
  EXPECT_THROW(MarkerTracker{o}, InvalidInput);
  o = {};
  o.calibration_frames = 0;
  EXPECT_THROW(MarkerTracker{o}, InvalidInput);
  MarkerTracker t;
  EXPECT_THROW(t.set_reference({}, {320, 240}), InvalidInput);
  const std::vector<cv::Point2f> nan{{NAN, 1.f}};
  EXPECT_THROW(t.set_reference(nan, {320, 240}), InvalidInput);
}
