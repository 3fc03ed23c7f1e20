// tactile::inference::LatestWorker and SensorHealth.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>

#include "tactile/inference/health.hpp"
#include "tactile/inference/worker.hpp"

using namespace tactile::inference;

TEST(LatestWorker, RunsEveryJobWhenNotBusy) {
  std::vector<int> seen;
  std::mutex m;
  LatestWorker<int> w([&](int& j) {
    std::lock_guard<std::mutex> l(m);
    seen.push_back(j);
  });
  for (int i = 0; i < 20; ++i) {
    EXPECT_TRUE(w.submit(i));
    w.wait_idle();
  }
  EXPECT_EQ(seen.size(), 20u);
  EXPECT_EQ(w.replaced(), 0u);
  EXPECT_EQ(w.submitted(), 20u);
}

TEST(LatestWorker, ANewerJobReplacesOneThatHasNotStarted) {
  std::promise<void> started, release;
  auto release_f = release.get_future().share();
  std::vector<int> seen;
  LatestWorker<int> w([&](int& j) {
    seen.push_back(j);
    if (j == 0) {
      started.set_value();
      release_f.wait();
    }
  });
  EXPECT_TRUE(w.submit(0));
  started.get_future().wait();  // job 0 runs and blocks
  EXPECT_TRUE(w.submit(1));     // pending
  EXPECT_FALSE(w.submit(2));    // replaces 1
  EXPECT_FALSE(w.submit(3));    // replaces 2
  release.set_value();
  w.wait_idle();
  EXPECT_EQ(seen, (std::vector<int>{0, 3}));
  EXPECT_EQ(w.replaced(), 2u);
}

TEST(LatestWorker, AnExceptionIsCountedAndTheWorkerGoesOn) {
  std::string error;
  std::atomic<int> ok{0};
  LatestWorker<int> w(
      [&](int& j) {
        if (j < 0) throw std::runtime_error("negative job " + std::to_string(j));
        ++ok;
      },
      [&](const std::string& e) { error = e; });
  w.submit(-4);
  w.wait_idle();
  w.submit(1);
  w.wait_idle();
  EXPECT_EQ(w.failed(), 1u);
  EXPECT_EQ(ok.load(), 1);
  EXPECT_EQ(error, "negative job -4");
  w.stop();
  EXPECT_FALSE(w.submit(2));
}

TEST(SensorHealth, StaleWarnErrorOk) {
  const int64_t s = 1'000'000'000;
  SensorHealth h("tactile/left/displacement", 1 * s, 3 * s);
  auto st = h.status(0);
  EXPECT_EQ(st.level, HealthLevel::Stale);
  EXPECT_NE(st.message.find("no field received on 'tactile/left/displacement'"), std::string::npos);
  h.input(10 * s);
  h.activity("classifying: stable 0.93");
  EXPECT_EQ(h.status(10 * s).level, HealthLevel::Ok);
  EXPECT_EQ(h.status(10 * s).message, "classifying: stable 0.93");
  h.warn(10 * s, "gap of 0.5 s");
  EXPECT_EQ(h.status(11 * s).level, HealthLevel::Warn);
  EXPECT_EQ(h.status(11 * s).message, "gap of 0.5 s");
  h.error(11 * s, "wrong grid");
  EXPECT_EQ(h.status(11 * s).level, HealthLevel::Error);
  h.input(13 * s);
  EXPECT_EQ(h.status(13 * s + s / 2).level, HealthLevel::Error);  // held for 3 s
  h.input(14 * s);
  EXPECT_EQ(h.status(14 * s + 1).level, HealthLevel::Ok);  // error and warning both expired
  EXPECT_EQ(h.status(16 * s).level, HealthLevel::Stale);
  EXPECT_NE(h.status(16 * s).message.find("for 2.0 s"), std::string::npos) << h.status(16 * s).message;
}
