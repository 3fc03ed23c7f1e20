// tactile::inference::EventWindow, Cadence, EventStream: resampling by stamps, gaps, duplicates, order, grids.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tactile/core/error.hpp"
#include "tactile/inference/window.hpp"
#include "tactile/nn/nn.hpp"
#include "test_models.hpp"

using namespace tactile;
using namespace tactile::inference;

namespace {

constexpr int64_t kPeriod = 33'333'333;  // 30 Hz, as WindowConfig::period_ns() rounds it
constexpr int64_t kT0 = 1'700'000'000'000'000'000;  // a realistic wall-clock stamp

WindowConfig paper() { return WindowConfig{.stride = 2, .frames = 12, .rows = 30, .cols = 30}; }

// A field whose every value is `v` (so interpolation is easy to check).
Field flat(float v, int rows = 30, int cols = 30) {
  Field f(rows, cols);
  std::fill(f.dx.begin(), f.dx.end(), v);
  std::fill(f.dy.begin(), f.dy.end(), -v);
  return f;
}

}  // namespace

TEST(WindowConfig, PeriodAndSpan) {
  const WindowConfig c = paper();
  EXPECT_EQ(c.period_ns(), kPeriod);
  EXPECT_EQ(c.sample_span_ns(), 22 * kPeriod);
}

TEST(WindowConfig, RejectsBadValuesNamingThem) {
  auto msg = [](WindowConfig c) {
    try {
      c.validate();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  WindowConfig c = paper();
  c.stride = 0;
  EXPECT_NE(msg(c).find("stride 0"), std::string::npos) << msg(c);
  c = paper();
  c.frames = 0;
  EXPECT_NE(msg(c).find("frames 0"), std::string::npos);
  c = paper();
  c.source_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(msg(c).find("source rate"), std::string::npos);
  c = paper();
  c.max_gap_s = 0.01;  // shorter than a period
  EXPECT_NE(msg(c).find("max gap"), std::string::npos);
  c = paper();
  c.tolerance = 0.7;
  EXPECT_NE(msg(c).find("tolerance"), std::string::npos);
  c = paper();
  c.rows = 0;
  EXPECT_NE(msg(c).find("expected grid 0x30"), std::string::npos);
  EXPECT_THROW(EventWindow{c}, InvalidInput);
}

TEST(EventWindow, RegularStreamMatchesCountBasedResampling) {
  EventWindow w(paper());
  std::vector<Field> all;
  for (int n = 0; n < 60; ++n) {
    all.push_back(test::synthetic_field(n));
    ASSERT_EQ(w.push(all.back(), kT0 + n * kPeriod), PushStatus::Accepted);
    // 12 frames at stride 2 need 23 fields.
    EXPECT_EQ(w.ready(), n >= 22) << n;
    if (!w.ready()) continue;
    const Sampled s = w.sample();
    const auto expect = nn::resample_stream(all, 2, 12);
    ASSERT_EQ(s.frames.size(), 12u);
    EXPECT_EQ(s.interpolated, 0);
    for (size_t k = 0; k < 12; ++k) {
      EXPECT_EQ(s.frames[k], expect[k]) << "n " << n << " k " << k;
      EXPECT_EQ(s.stamps_ns[k], kT0 + (n - 22 + 2 * static_cast<int64_t>(k)) * kPeriod);
    }
  }
  // Only about 1 s is kept.
  EXPECT_LE(w.size(), 32u);
  EXPECT_GE(w.size(), 30u);
  EXPECT_EQ(w.counters().accepted, 60u);
}

TEST(EventWindow, JitteredStampsStillPickTheNearestField) {
  EventWindow w(paper());
  std::vector<Field> all;
  for (int n = 0; n < 40; ++n) {
    all.push_back(test::synthetic_field(n, 3));
    const int64_t jitter = ((n * 7) % 5 - 2) * 2'000'000;  // +-4 ms, below the 8.3 ms tolerance
    ASSERT_EQ(w.push(all.back(), kT0 + n * kPeriod + jitter), PushStatus::Accepted);
  }
  const Sampled s = w.sample();
  EXPECT_EQ(s.interpolated, 0);
  const auto expect = nn::resample_stream(all, 2, 12);
  for (size_t k = 0; k < 12; ++k) EXPECT_EQ(s.frames[k], expect[k]) << k;
}

TEST(EventWindow, MissingFieldAtASampleTimeIsInterpolated) {
  EventWindow w(paper());
  // Field n has value n. Sample times (newest 30): 8, 10, ..., 30. Drop field 20 (a sample time) and 25 (not).
  for (int n = 0; n <= 30; ++n) {
    if (n == 20 || n == 25) continue;
    ASSERT_EQ(w.push(flat(static_cast<float>(n)), kT0 + n * kPeriod), PushStatus::Accepted);
  }
  const Sampled s = w.sample();
  ASSERT_EQ(s.frames.size(), 12u);
  EXPECT_EQ(s.interpolated, 1);
  for (size_t k = 0; k < 12; ++k) {
    const float expect = static_cast<float>(8 + 2 * k);
    EXPECT_NEAR(s.frames[k].dx[0], expect, 1e-4) << k;
    EXPECT_NEAR(s.frames[k].dy[17], -expect, 1e-4) << k;
    EXPECT_EQ(s.interpolated_at[k], k == 6 ? 1 : 0) << k;  // frame 20 is the 7th sample
  }
  EXPECT_EQ(s.stamps_ns[6], kT0 + 20 * kPeriod);
  EXPECT_EQ(w.counters().interpolated, 1u);
}

TEST(EventWindow, ReadyByTimeNotByCount) {
  // Half the fields missing (15 Hz input on a 30 Hz config, gap 66 ms < max gap): ready after 0.733 s of
  // stream, i.e. after 12 fields, not 23; every odd sample time is interpolated.
  EventWindow w(paper());
  int pushed = 0;
  for (int n = 0; n <= 22; n += 2) {
    ASSERT_EQ(w.push(flat(static_cast<float>(n)), kT0 + n * kPeriod), PushStatus::Accepted);
    ++pushed;
  }
  EXPECT_EQ(pushed, 12);
  ASSERT_TRUE(w.ready());
  EXPECT_EQ(w.sample().interpolated, 0);  // sample times 0, 2, ..., 22 all have a field
  ASSERT_EQ(w.push(flat(23.f), kT0 + 23 * kPeriod), PushStatus::Accepted);
  const Sampled s = w.sample();  // sample times 1, 3, ..., 23: 1..21 interpolated
  EXPECT_EQ(s.interpolated, 11);
  for (size_t k = 0; k < 12; ++k) EXPECT_NEAR(s.frames[k].dx[5], static_cast<float>(1 + 2 * k), 1e-4);
}

TEST(EventWindow, GapLongerThanMaxRestartsTheWindow) {
  EventWindow w(paper());
  for (int n = 0; n < 30; ++n) w.push(flat(1.f), kT0 + n * kPeriod);
  ASSERT_TRUE(w.ready());
  // 0.2 s is the default max gap: 6 periods (0.2 s) is kept, 7 (0.233 s) restarts.
  EXPECT_EQ(w.push(flat(1.f), kT0 + 35 * kPeriod), PushStatus::Accepted);
  EXPECT_EQ(w.push(flat(2.f), kT0 + 42 * kPeriod), PushStatus::ResetGap);
  EXPECT_EQ(w.size(), 1u);
  EXPECT_FALSE(w.ready());
  EXPECT_NE(w.last_event().find("gap of 0.233 s"), std::string::npos) << w.last_event();
  EXPECT_EQ(w.counters().reset_gap, 1u);
  EXPECT_THROW(w.sample(), Error);
  for (int n = 43; n < 43 + 22; ++n) w.push(flat(3.f), kT0 + n * kPeriod);
  EXPECT_TRUE(w.ready());
  EXPECT_EQ(w.sample().frames.front().dx[0], 2.f);  // the field that restarted the window is its oldest
}

TEST(EventWindow, DuplicatesAndOutOfOrderAreDroppedWithoutChangingTheWindow) {
  EventWindow w(paper());
  for (int n = 0; n < 25; ++n) w.push(flat(static_cast<float>(n)), kT0 + n * kPeriod);
  const Sampled before = w.sample();
  EXPECT_EQ(w.push(flat(99.f), kT0 + 24 * kPeriod), PushStatus::Duplicate);
  EXPECT_EQ(w.push(flat(99.f), kT0 + 20 * kPeriod), PushStatus::OutOfOrder);
  EXPECT_EQ(w.push(flat(99.f), kT0 + 20 * kPeriod + 5), PushStatus::OutOfOrder);
  EXPECT_NE(w.last_event().find("older than the newest"), std::string::npos);
  const Sampled after = w.sample();
  EXPECT_EQ(before.frames, after.frames);
  EXPECT_EQ(before.stamps_ns, after.stamps_ns);
  EXPECT_EQ(w.counters().duplicate, 1u);
  EXPECT_EQ(w.counters().out_of_order, 2u);
  EXPECT_EQ(w.counters().accepted, 25u);
}

TEST(EventWindow, StampFarInThePastIsARestartedSource) {
  EventWindow w(paper());
  for (int n = 0; n < 25; ++n) w.push(flat(1.f), kT0 + n * kPeriod);
  // A replay that loops: back by 0.8 s is out of order, back by 5 s restarts.
  EXPECT_EQ(w.push(flat(2.f), kT0 + 24 * kPeriod - 800'000'000), PushStatus::OutOfOrder);
  EXPECT_EQ(w.push(flat(2.f), kT0 - 5'000'000'000), PushStatus::ResetBackwards);
  EXPECT_EQ(w.size(), 1u);
  EXPECT_EQ(w.newest_ns(), kT0 - 5'000'000'000);
  EXPECT_EQ(w.counters().reset_backwards, 1u);
}

TEST(EventWindow, GridChangeRestartsAndWrongGridIsDropped) {
  WindowConfig any = paper();
  any.rows = any.cols = 0;
  EventWindow w(any);
  for (int n = 0; n < 25; ++n) w.push(flat(1.f), kT0 + n * kPeriod);
  EXPECT_EQ(w.push(flat(1.f, 20, 20), kT0 + 25 * kPeriod), PushStatus::ResetGrid);
  EXPECT_EQ(w.size(), 1u);
  EXPECT_EQ(w.rows(), 20);
  EXPECT_NE(w.last_event().find("grid changed from 30x30 to 20x20"), std::string::npos) << w.last_event();

  EventWindow m(paper());  // expects 30x30 (the model's grid)
  EXPECT_EQ(m.push(flat(1.f, 20, 20), kT0), PushStatus::WrongGrid);
  EXPECT_TRUE(m.empty());
  EXPECT_NE(m.last_event().find("model reads 30x30"), std::string::npos);
  EXPECT_EQ(m.counters().wrong_grid, 1u);
}

TEST(EventWindow, NonFiniteOrMisSizedFieldsNeverEnter) {
  EventWindow w(paper());
  for (int n = 0; n < 25; ++n) w.push(flat(1.f), kT0 + n * kPeriod);
  Field nan = flat(1.f);
  nan.dx[123] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(w.push(nan, kT0 + 25 * kPeriod), PushStatus::Invalid);
  Field inf = flat(1.f);
  inf.dy[5] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(w.push(inf, kT0 + 25 * kPeriod), PushStatus::Invalid);
  Field short_f = flat(1.f);
  short_f.dx.pop_back();
  EXPECT_EQ(w.push(short_f, kT0 + 25 * kPeriod), PushStatus::Invalid);
  EXPECT_EQ(w.push(Field{}, kT0 + 25 * kPeriod), PushStatus::Invalid);
  EXPECT_EQ(w.counters().invalid, 4u);
  for (const Field& f : w.sample().frames)
    for (float v : f.dx) ASSERT_TRUE(std::isfinite(v));
}

TEST(EventWindow, ExtremeStampsDoNotOverflow) {
  EventWindow w(paper());
  EXPECT_EQ(w.push(flat(1.f), std::numeric_limits<int64_t>::max()), PushStatus::Accepted);
  EXPECT_EQ(w.push(flat(1.f), std::numeric_limits<int64_t>::min()), PushStatus::ResetBackwards);
  EXPECT_EQ(w.push(flat(1.f), std::numeric_limits<int64_t>::max()), PushStatus::ResetGap);
  EXPECT_FALSE(w.ready());
}

TEST(EventWindow, DenseStreamIsBounded) {
  EventWindow w(paper());
  for (int64_t n = 0; n < 5000; ++n) w.push(flat(1.f), kT0 + n * 1000000);  // 1 kHz
  EXPECT_LE(w.size(), 256u);
  // Thinned, not truncated: the window still covers about 1 s and gives 12 frames.
  EXPECT_TRUE(w.ready());
  EXPECT_GE(w.newest_ns() - w.oldest_ns(), 900'000'000);
  EXPECT_EQ(w.sample().frames.size(), 12u);
}

TEST(Cadence, FirstReadyThenEveryNth) {
  EventStream s(paper(), 2);
  std::vector<int> due;
  for (int n = 0; n < 30; ++n)
    if (s.push(flat(1.f), kT0 + n * kPeriod).window) due.push_back(n);
  EXPECT_EQ(due, (std::vector<int>{22, 24, 26, 28}));
  // Duplicates and drops do not count; a restart waits for a full window again.
  EXPECT_FALSE(s.push(flat(1.f), kT0 + 29 * kPeriod).window);
  EXPECT_TRUE(s.push(flat(1.f), kT0 + 30 * kPeriod).window);
  EXPECT_EQ(s.push(flat(1.f), kT0 + 100 * kPeriod).status, PushStatus::ResetGap);
  due.clear();
  for (int n = 101; n < 130; ++n)
    if (s.push(flat(1.f), kT0 + n * kPeriod).window) due.push_back(n);
  EXPECT_EQ(due.front(), 122);
  EXPECT_EQ(due[1], 124);
  EXPECT_THROW(Cadence(0), InvalidInput);
}

TEST(Cadence, EveryFieldAndEveryThird) {
  for (int every : {1, 3}) {
    EventStream s(paper(), every);
    int outputs = 0;
    for (int n = 0; n < 22 + 30; ++n) outputs += s.push(flat(1.f), kT0 + n * kPeriod).window ? 1 : 0;
    EXPECT_EQ(outputs, every == 1 ? 30 : 10) << every;
  }
}

TEST(DurationStats, NearestRankPercentiles) {
  DurationStats d;
  for (int i = 1; i <= 100; ++i) d.add(i * 1000);
  auto s = d.take();
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.p50_ns, 50'000);
  EXPECT_EQ(s.p90_ns, 90'000);
  EXPECT_EQ(s.p99_ns, 99'000);
  EXPECT_EQ(s.max_ns, 100'000);
  EXPECT_EQ(d.take().count, 0u);  // take() clears
  d.add(7);
  s = d.take();
  EXPECT_EQ(s.p50_ns, 7);
  EXPECT_EQ(s.p99_ns, 7);
}
