// tactile dataset's generator: counts, splits, labels, determinism across thread counts, both sources.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "field_metrics.hpp"
#include "generate.hpp"
#include "tactile/core/error.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/sim/objects.hpp"
#include "tactile/sim/sensor.hpp"

namespace tactile::datagen {
namespace {

std::filesystem::path tmp(const std::string& name) {
  const char* t = std::getenv("TACTILE_TEST_TMP");
  std::filesystem::path dir = t ? t : std::filesystem::temp_directory_path() / "sim_dataset_gen_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

GenerateOptions small_truth() {
  GenerateOptions o;
  o.per_class = 10;
  o.held_out_per_class = 1;
  o.source = Source::GroundTruth;
  o.progress = false;
  return o;
}

TEST(DatasetGen, GroundTruthCountsSplitsAndLabels) {
  const auto path = tmp("truth.tds");
  const auto rep = generate_dataset(small_truth(), path);
  EXPECT_EQ(rep.samples, 77u);
  EXPECT_EQ(rep.held_out, 7u);
  EXPECT_EQ(rep.validation, 7u) << "1 of 10 per class";
  const auto d = dataset::read_dataset(path);
  ASSERT_EQ(d.samples.size(), 77u);
  EXPECT_EQ(d.metadata.at("source"), "ground_truth");
  int per_class[kNumEventClasses] = {};
  for (const auto& s : d.samples) {
    ++per_class[static_cast<int>(s.label)];
    ASSERT_EQ(s.frames.size(), 30u);
    EXPECT_EQ(s.frames[0].rows, 30);
    EXPECT_EQ(s.frames[0].bounds, sim::default_grid(640, 480));
    EXPECT_FLOAT_EQ(s.rate_hz, 30.f);
    EXPECT_NE(s.seed, 0u);
    bool held = false;
    for (const auto& o : sim::objects(sim::ObjectSet::HeldOut)) held |= o.name == s.object;
    EXPECT_EQ(held, s.split == dataset::Split::HeldOut) << s.object;
    if (s.label == EventClass::Noncontact) {
      EXPECT_LT(sim::test::mean_magnitude(s.frames.back()), 0.15);
    }
  }
  for (int c = 0; c < kNumEventClasses; ++c) EXPECT_EQ(per_class[c], 11);
}

TEST(DatasetGen, SameFileForAnyThreadCount) {
  auto o = small_truth();
  o.per_class = 4;
  generate_dataset(o, tmp("t1.tds"));
  o.threads = 2;
  generate_dataset(o, tmp("t2.tds"));
  const auto a = dataset::read_dataset(tmp("t1.tds"));
  const auto b = dataset::read_dataset(tmp("t2.tds"));
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t i = 0; i < a.samples.size(); ++i) EXPECT_EQ(a.samples[i], b.samples[i]) << "sample " << i;
  o.seed = 2;
  generate_dataset(o, tmp("t3.tds"));
  EXPECT_NE(dataset::read_dataset(tmp("t3.tds")).samples[0], a.samples[0]);
}

TEST(DatasetGen, AClassSubsetIsTheFullSetsWindowsOfThoseClasses) {
  auto o = small_truth();
  generate_dataset(o, tmp("all.tds"));
  o.classes = {EventClass::RotationalSlip, EventClass::Noncontact};
  const auto rep = generate_dataset(o, tmp("two.tds"));
  EXPECT_EQ(rep.samples, 22u);
  const auto all = dataset::read_dataset(tmp("all.tds"));
  const auto two = dataset::read_dataset(tmp("two.tds"));
  EXPECT_EQ(two.metadata.at("classes"), "rotational_slip,noncontact");
  std::vector<dataset::Sample> expected;
  for (const auto& s : all.samples)
    if (s.label == EventClass::RotationalSlip || s.label == EventClass::Noncontact) expected.push_back(s);
  ASSERT_EQ(two.samples.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(two.samples[i], expected[i]) << "sample " << i;
  o.classes = {EventClass::Stable, EventClass::Stable};
  EXPECT_THROW(generate_dataset(o, tmp("bad.tds")), InvalidInput);
}

TEST(DatasetGen, PipelineSourceTracksRenderedFrames) {
  GenerateOptions o;
  o.per_class = 1;
  o.held_out_per_class = 0;
  o.sensor = sim::SensorModel::fv320();
  o.progress = false;
  const auto path = tmp("pipeline.tds");
  const auto rep = generate_dataset(o, path);
  EXPECT_EQ(rep.samples, 7u);
  EXPECT_EQ(rep.unmeasured_frames, 0u) << "the tracker has its reference before the window";
  const auto d = dataset::read_dataset(path);
  EXPECT_EQ(d.metadata.at("source"), "pipeline");
  for (const auto& s : d.samples) {
    ASSERT_EQ(s.frames.size(), 30u);
    EXPECT_EQ(s.frames[0].bounds, sim::default_grid(320, 240));
    for (const auto& f : s.frames)
      for (size_t k = 0; k < f.size(); ++k) ASSERT_TRUE(std::isfinite(f.dx[k]) && std::isfinite(f.dy[k]));
  }
}

TEST(DatasetGen, BadOptionsAreRejected) {
  auto o = small_truth();
  o.per_class = -1;
  EXPECT_THROW(generate_dataset(o, tmp("bad.tds")), InvalidInput);
  o = small_truth();
  o.per_class = 0;
  o.held_out_per_class = 0;
  EXPECT_THROW(generate_dataset(o, tmp("bad.tds")), InvalidInput);
  o = small_truth();
  o.threads = 0;
  EXPECT_THROW(generate_dataset(o, tmp("bad.tds")), InvalidInput);
  EXPECT_THROW(generate_dataset(small_truth(), "/nonexistent-dir/x/y.tds"), Error);
}

}  // namespace
}  // namespace tactile::datagen
