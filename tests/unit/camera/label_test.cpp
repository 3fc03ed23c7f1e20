#include <gtest/gtest.h>

#include <filesystem>

#include "labeller.hpp"
#include "tactile/core/error.hpp"

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::label;

namespace {

fs::path tmp_file(const std::string& name) {
  const char* base = std::getenv("TACTILE_TEST_TMP");
  fs::path dir = fs::path(base ? base : "/tmp/tactile-label-unit");
  fs::create_directories(dir);
  fs::remove(dir / name);
  return dir / name;
}

/// Frame i has dx = i everywhere, so a stored window tells which frames it holds.
FieldFrame frame(uint64_t i, bool valid = true) {
  FieldFrame f;
  f.field = Field(30, 30);
  std::fill(f.field.dx.begin(), f.field.dx.end(), static_cast<float>(i));
  f.index = i;
  f.stamp = from_nanoseconds(static_cast<int64_t>(i) * 33'333'333);
  f.valid = valid;
  return f;
}

}  // namespace

TEST(ParseKeys, TimesSortedAndErrors) {
  const auto k = parse_keys("u@3.0,1@2,q@5.5");
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0].key, '1');
  EXPECT_DOUBLE_EQ(k[0].t, 2.0);
  EXPECT_EQ(k[2].key, 'q');
  EXPECT_TRUE(parse_keys("").empty());
  EXPECT_THROW(parse_keys("9@1"), InvalidInput);
  EXPECT_THROW(parse_keys("1@x"), InvalidInput);
  EXPECT_THROW(parse_keys("12@1"), InvalidInput);
  EXPECT_THROW(parse_keys("1@-1"), InvalidInput);
}

TEST(DelayFrames, PaperDelayIsThreeFramesAt30Hz) {
  EXPECT_EQ(delay_frames(100, 30), 3);
  EXPECT_EQ(delay_frames(0, 30), 0);
  EXPECT_EQ(delay_frames(200, 60), 12);
}

TEST(Labeller, WindowIsShiftedBackByTheDelay) {
  const auto path = tmp_file("shift.tds");
  LabelOptions o;
  o.delay_frames = 3;
  o.object = "pen";
  {
    Labeller lab(path, o, false, {{"generator", "test"}});
    for (uint64_t i = 0; i < 100; ++i) lab.push(frame(i));
    const auto a = lab.label(EventClass::Rolling);
    ASSERT_TRUE(a.ok) << a.message;
    EXPECT_EQ(a.press_index, 99u);
    EXPECT_EQ(a.last_index, 96u);
    EXPECT_EQ(a.first_index, 67u);
    EXPECT_EQ(lab.count(EventClass::Rolling), 1);
  }
  const auto ds = dataset::read_dataset(path);
  ASSERT_EQ(ds.samples.size(), 1u);
  const auto& s = ds.samples[0];
  EXPECT_EQ(s.label, EventClass::Rolling);
  EXPECT_EQ(s.object, "pen");
  ASSERT_EQ(s.frames.size(), 30u);
  EXPECT_FLOAT_EQ(s.frames.front().dx[0], 67.f);
  EXPECT_FLOAT_EQ(s.frames.back().dx[0], 96.f);
  EXPECT_EQ(ds.metadata.at("generator"), "test");
}

TEST(Labeller, UndoRemovesTheLastSampleOnly) {
  const auto path = tmp_file("undo.tds");
  {
    Labeller lab(path, {}, false, {});
    for (uint64_t i = 0; i < 40; ++i) lab.push(frame(i));
    ASSERT_TRUE(lab.label(EventClass::Stable).ok);
    lab.push(frame(40));
    ASSERT_TRUE(lab.label(EventClass::MakingContact).ok);
    EXPECT_EQ(lab.total(), 2);
    const auto u = lab.undo();
    EXPECT_TRUE(u.ok);
    EXPECT_EQ(u.label, EventClass::MakingContact);
    EXPECT_EQ(lab.total(), 1);
    EXPECT_EQ(lab.count(EventClass::MakingContact), 0);
    EXPECT_TRUE(lab.undo().ok);
    EXPECT_FALSE(lab.undo().ok);  // nothing left
    lab.push(frame(41));
    ASSERT_TRUE(lab.label(EventClass::Noncontact).ok);
  }
  const auto ds = dataset::read_dataset(path);
  ASSERT_EQ(ds.samples.size(), 1u);
  EXPECT_EQ(ds.samples[0].label, EventClass::Noncontact);
}

TEST(Labeller, UndoDepthCommitsOlderSamples) {
  const auto path = tmp_file("depth.tds");
  LabelOptions o;
  o.undo_depth = 2;
  Labeller lab(path, o, false, {});
  for (uint64_t i = 0; i < 40; ++i) lab.push(frame(i));
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(lab.label(EventClass::Stable).ok);
  EXPECT_TRUE(lab.undo().ok);
  EXPECT_TRUE(lab.undo().ok);
  EXPECT_FALSE(lab.undo().ok);  // the first two are in the file already
  EXPECT_EQ(lab.count(EventClass::Stable), 2);
  lab.close();
  EXPECT_EQ(dataset::read_dataset(path).samples.size(), 2u);
}

TEST(Labeller, RefusesShortGappyOrUnreferencedWindows) {
  const auto path = tmp_file("refuse.tds");
  Labeller lab(path, {}, false, {});
  EXPECT_FALSE(lab.label(EventClass::Stable).ok);
  for (uint64_t i = 0; i < 20; ++i) lab.push(frame(i));
  auto a = lab.label(EventClass::Stable);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.message.find("not enough frames"), std::string::npos);
  for (uint64_t i = 20; i < 40; ++i) lab.push(frame(i, i != 25));
  a = lab.label(EventClass::Stable);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.message.find("reference"), std::string::npos);
  lab.clear_frames();
  for (uint64_t i = 100; i < 140; ++i) lab.push(frame(i == 120 ? 200 : i));
  a = lab.label(EventClass::Stable);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.message.find("gap"), std::string::npos);
  EXPECT_EQ(lab.total(), 0);
}

TEST(Labeller, ResumeKeepsAndCountsEarlierSamples) {
  const auto path = tmp_file("resume.tds");
  {
    Labeller lab(path, {}, false, {{"session", "1"}});
    for (uint64_t i = 0; i < 40; ++i) lab.push(frame(i));
    ASSERT_TRUE(lab.label(EventClass::TranslationalSlip).ok);
  }
  {
    Labeller lab(path, {}, true, {});
    EXPECT_EQ(lab.count(EventClass::TranslationalSlip), 1);
    for (uint64_t i = 0; i < 40; ++i) lab.push(frame(i));
    ASSERT_TRUE(lab.label(EventClass::RotationalSlip).ok);
  }
  const auto ds = dataset::read_dataset(path);
  ASSERT_EQ(ds.samples.size(), 2u);
  EXPECT_EQ(ds.samples[0].label, EventClass::TranslationalSlip);
  EXPECT_EQ(ds.samples[1].label, EventClass::RotationalSlip);
  EXPECT_EQ(ds.metadata.at("session"), "1");
}

TEST(Labeller, RefusesWindowsWithAStampGap) {
  const auto path = tmp_file("stampgap.tds");
  Labeller lab(path, {}, false, {});
  for (uint64_t i = 0; i < 40; ++i) {
    auto f = frame(i);
    if (i >= 20) f.stamp = from_nanoseconds(to_nanoseconds(f.stamp) + 500'000'000);  // half a second lost
    lab.push(f);
  }
  const auto a = lab.label(EventClass::Stable);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.message.find("gap of 533 ms"), std::string::npos) << a.message;
}
