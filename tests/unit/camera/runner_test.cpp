#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tactile/services/camera_runner.hpp"

using namespace tactile;
using namespace tactile::camera;

namespace {

/// A source the test controls: n frames, then Finished; or fails while `failing` is set.
class FakeSource : public FrameSource {
 public:
  explicit FakeSource(int frames, bool self_paced = false) : frames_(frames), self_paced_(self_paced) {}
  ReadStatus read(CapturedFrame& out) override {
    if (failing) return ReadStatus::Failed;
    if (produced_ >= frames_) return ReadStatus::Finished;
    ++produced_;
    if (self_paced_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      out.stamp = from_nanoseconds(1'000'000'000LL * produced_);
    }
    out.image = cv::Mat(4, 4, CV_8UC1, cv::Scalar(produced_));
    return ReadStatus::Frame;
  }
  bool self_paced() const override { return self_paced_; }
  double rate_hz() const override { return 200.0; }
  cv::Size size() const override { return {4, 4}; }
  std::string encoding() const override { return "mono8"; }
  std::string describe() const override { return "fake"; }
  std::string error() const override { return "fake failure"; }
  std::atomic<bool> failing{false};

 private:
  int frames_;
  bool self_paced_;
  int produced_ = 0;
};

void wait_until(const std::function<bool()>& done) {
  for (int i = 0; i < 2000 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

}  // namespace

TEST(SourceRunner, DeliversEveryFrameInOrderWithIncreasingStampsThenFinishes) {
  std::vector<int> values;
  std::vector<int64_t> stamps;
  std::vector<uint64_t> indices;
  SourceRunner r(std::make_unique<FakeSource>(20), {}, [&](CapturedFrame& f) {
    values.push_back(f.image.at<uint8_t>(0, 0));
    stamps.push_back(to_nanoseconds(f.stamp));
    indices.push_back(f.index);
    return true;
  });
  r.start();
  wait_until([&] { return r.finished(); });
  r.stop();
  ASSERT_EQ(values.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(values[i], i + 1);
    EXPECT_EQ(indices[i], static_cast<uint64_t>(i));
    if (i > 0) {
      EXPECT_GT(stamps[i], stamps[i - 1]);
    }
  }
  const auto st = r.stats();
  EXPECT_EQ(st.frames, 20u);
  EXPECT_TRUE(st.finished);
  EXPECT_DOUBLE_EQ(r.rate_hz(), 200.0);
}

TEST(SourceRunner, SlowSinkMakesDroppedTicksNotABurst) {
  RunnerOptions o;
  o.rate_hz = 100;
  SourceRunner r(std::make_unique<FakeSource>(6), o, [&](CapturedFrame&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(35));  // 3.5 periods
    return true;
  });
  r.start();
  wait_until([&] { return r.finished(); });
  r.stop();
  const auto st = r.stats();
  EXPECT_EQ(st.frames, 6u);
  EXPECT_GE(st.dropped, 6u);  // about 3 ticks skipped per frame
  EXPECT_GE(st.late, 1u);
}

TEST(SourceRunner, SelfPacedSourceKeepsItsStamps) {
  std::vector<int64_t> stamps;
  SourceRunner r(std::make_unique<FakeSource>(3, true), {}, [&](CapturedFrame& f) {
    stamps.push_back(to_nanoseconds(f.stamp));
    return true;
  });
  r.start();
  wait_until([&] { return r.finished(); });
  r.stop();
  EXPECT_EQ(stamps, (std::vector<int64_t>{1'000'000'000, 2'000'000'000, 3'000'000'000}));
}

TEST(SourceRunner, FailingSourceIsRetriedAndRecovers) {
  auto src = std::make_unique<FakeSource>(1000);
  FakeSource* fake = src.get();
  fake->failing = true;
  RunnerOptions o;
  o.retry = std::chrono::milliseconds(10);
  std::atomic<int> frames{0};
  SourceRunner r(std::move(src), o, [&](CapturedFrame&) {
    ++frames;
    return true;
  });
  r.start();
  wait_until([&] { return r.stats().failures >= 2; });
  auto st = r.stats();
  EXPECT_TRUE(st.failed);
  EXPECT_EQ(st.error, "fake failure");
  EXPECT_EQ(frames.load(), 0);
  fake->failing = false;
  wait_until([&] { return frames.load() >= 3; });
  st = r.stats();
  EXPECT_FALSE(st.failed);
  EXPECT_GE(st.frames, 3u);
  r.stop();
}

TEST(SourceRunner, SinkReturningFalseStops) {
  int n = 0;
  SourceRunner r(std::make_unique<FakeSource>(100), {}, [&](CapturedFrame&) { return ++n < 5; });
  r.start();
  wait_until([&] { return r.stats().frames >= 5; });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  r.stop();
  EXPECT_EQ(n, 5);
}
