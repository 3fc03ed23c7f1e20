#include "scratch.hpp"
#include "tactile/dataset/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "tactile/core/error.hpp"
#include "tactile/dataset/csv.hpp"

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::dataset;

namespace {

fs::path tmp_dir(const std::string& name) { return tactile::test::scratch_dir(name, "tactile-dataset-test"); }

Sample random_sample(uint64_t seed, int frames = 30) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.f, 0.5f);
  Sample s;
  s.label = static_cast<EventClass>(seed % kNumEventClasses);
  s.split = static_cast<Split>(seed % 3);
  s.object = "object_" + std::to_string(seed);
  s.seed = seed;
  for (int f = 0; f < frames; ++f) {
    Field fl(kFieldRows, kFieldCols);
    fl.bounds = {46.f, 594.f, 74.f, 406.f};
    for (auto& v : fl.dx) v = n(rng);
    for (auto& v : fl.dy) v = n(rng);
    s.frames.push_back(std::move(fl));
  }
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

}  // namespace

TEST(Dataset, RoundTripIsExact) {
  const auto dir = tmp_dir("roundtrip");
  Dataset d;
  d.metadata = {{"generator", "test"}, {"source", "random"}};
  for (uint64_t i = 0; i < 150; ++i) d.samples.push_back(random_sample(i + 1));
  d.samples[3].frames.resize(5);  // samples may differ in length
  write_dataset(dir / "a.tds", d, {.samples_per_chunk = 16});
  EXPECT_FALSE(fs::exists(dir / "a.tds.partial"));
  const Dataset r = read_dataset(dir / "a.tds");
  EXPECT_EQ(r.metadata, d.metadata);
  ASSERT_EQ(r.samples.size(), d.samples.size());
  for (size_t i = 0; i < d.samples.size(); ++i) EXPECT_EQ(r.samples[i], d.samples[i]) << i;
  const Summary s = read_summary(dir / "a.tds");
  EXPECT_EQ(s.samples, 150u);
  EXPECT_EQ(s.chunks, 10u);
  EXPECT_EQ(s.version, kFormatVersion);
  EXPECT_EQ(r.of_split(Split::HeldOut).size(), 50u);
}

// for_each_sample streams the samples of read_dataset, in the same order, and refuses what it refuses.
TEST(Dataset, ForEachSampleStreamsWhatReadDatasetReads) {
  const auto dir = tmp_dir("stream");
  Dataset d;
  d.metadata = {{"generator", "test"}};
  for (uint64_t i = 0; i < 40; ++i) d.samples.push_back(random_sample(i + 7));
  write_dataset(dir / "s.tds", d, {.samples_per_chunk = 6});
  std::vector<Sample> seen;
  const Metadata m = for_each_sample(dir / "s.tds", [&](Sample& s) { seen.push_back(std::move(s)); });
  EXPECT_EQ(m, d.metadata);
  EXPECT_EQ(seen, d.samples);
  // Cut inside the last chunk: refused before any sample is visited, or the whole chunks on request.
  const std::string bytes = slurp(dir / "s.tds");
  spit(dir / "cut.tds", bytes.substr(0, bytes.size() - 200));
  size_t visited = 0;
  EXPECT_THROW(for_each_sample(dir / "cut.tds", [&](Sample&) { ++visited; }), InvalidInput);
  EXPECT_EQ(visited, 0u);
  for_each_sample(dir / "cut.tds", [&](Sample&) { ++visited; }, {.allow_truncated = true});
  EXPECT_EQ(visited, read_dataset(dir / "cut.tds", {.allow_truncated = true}).samples.size());
  EXPECT_EQ(visited, 36u);  // 6 whole chunks of 6
  EXPECT_THROW(for_each_sample(dir / "missing.tds", [](Sample&) {}), IoError);
}

TEST(Dataset, SingleThreadAndEmptyFile) {
  const auto dir = tmp_dir("empty");
  write_dataset(dir / "e.tds", Dataset{});
  EXPECT_TRUE(read_dataset(dir / "e.tds").samples.empty());
  Dataset d;
  for (uint64_t i = 0; i < 10; ++i) d.samples.push_back(random_sample(i));
  write_dataset(dir / "b.tds", d, {.samples_per_chunk = 3});
  EXPECT_EQ(read_dataset(dir / "b.tds", {.threads = 1}).samples, d.samples);
}

TEST(Dataset, IsDatasetFileReadsTheMagic) {
  const auto dir = tmp_dir("magic");
  write_dataset(dir / "d.tds", Dataset{});
  std::ofstream(dir / "other.bin", std::ios::binary) << "\x89MCAP0\r\n";
  std::ofstream(dir / "short.bin", std::ios::binary) << "TACT";
  EXPECT_TRUE(is_dataset_file(dir / "d.tds"));
  EXPECT_FALSE(is_dataset_file(dir / "other.bin"));
  EXPECT_FALSE(is_dataset_file(dir / "short.bin"));
  EXPECT_FALSE(is_dataset_file(dir / "missing.tds"));
}

TEST(Dataset, IncrementalWriterKeepsPartialUntilClose) {
  const auto dir = tmp_dir("incremental");
  Writer w(dir / "g.tds", {{"k", "v"}}, {.samples_per_chunk = 4});
  for (uint64_t i = 0; i < 10; ++i) w.add(random_sample(i));
  w.flush();
  EXPECT_FALSE(fs::exists(dir / "g.tds"));
  ASSERT_TRUE(fs::exists(dir / "g.tds.partial"));
  // A reader of the unfinished file: an error by default, the flushed samples on request.
  try {
    read_dataset(dir / "g.tds.partial");
    FAIL() << "unfinished file accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("truncated or unfinished"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_dataset(dir / "g.tds.partial", {.allow_truncated = true}).samples.size(), 10u);
  w.close();
  EXPECT_EQ(w.count(), 10u);
  EXPECT_TRUE(fs::exists(dir / "g.tds"));
  EXPECT_EQ(read_dataset(dir / "g.tds").samples.size(), 10u);
}

TEST(Dataset, TruncationAnywhereIsAClearError) {
  const auto dir = tmp_dir("truncated");
  Dataset d;
  for (uint64_t i = 0; i < 12; ++i) d.samples.push_back(random_sample(i, 4));
  write_dataset(dir / "t.tds", d, {.samples_per_chunk = 5});
  const std::string bytes = slurp(dir / "t.tds");
  // Every cut point from a sparse sweep plus the last 40 bytes (footer and trailer).
  std::vector<size_t> cuts;
  for (size_t n = 0; n < bytes.size(); n += 997) cuts.push_back(n);
  for (size_t n = bytes.size() - 40; n < bytes.size(); ++n) cuts.push_back(n);
  for (size_t n : cuts) {
    spit(dir / "cut.tds", bytes.substr(0, n));
    EXPECT_THROW(read_dataset(dir / "cut.tds"), InvalidInput) << "cut at " << n;
    // Recovery returns only whole chunks, never more samples than were written.
    try {
      const auto r = read_dataset(dir / "cut.tds", {.allow_truncated = true});
      EXPECT_LE(r.samples.size(), 12u);
      EXPECT_EQ(r.samples.size() % 5 == 0 || r.samples.size() == 12, true);
    } catch (const InvalidInput&) {
      // a cut inside the file header cannot be recovered
    }
  }
}

TEST(Dataset, CorruptionIsDetected) {
  const auto dir = tmp_dir("corrupt");
  Dataset d;
  for (uint64_t i = 0; i < 12; ++i) d.samples.push_back(random_sample(i, 4));
  write_dataset(dir / "c.tds", d, {.samples_per_chunk = 5});
  const std::string bytes = slurp(dir / "c.tds");
  int detected = 0;
  int tried = 0;
  for (size_t pos = 0; pos < bytes.size(); pos += 53) {
    std::string b = bytes;
    b[pos] = static_cast<char>(b[pos] ^ 0x5a);
    spit(dir / "x.tds", b);
    ++tried;
    try {
      read_dataset(dir / "x.tds");
    } catch (const InvalidInput& e) {
      ++detected;
      EXPECT_NE(std::string(e.what()).find("x.tds"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(detected, tried);  // every flipped byte is caught by a checksum, a magic or a bound
}

TEST(Dataset, WrongMagicAndVersion) {
  const auto dir = tmp_dir("magic");
  spit(dir / "n.tds", "this is not a dataset at all");
  try {
    read_dataset(dir / "n.tds");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not a tactile dataset"), std::string::npos) << e.what();
  }
  write_dataset(dir / "v.tds", Dataset{});
  std::string b = slurp(dir / "v.tds");
  b[12] = 7;  // version field (first byte of the header body)
  spit(dir / "v.tds", b);
  EXPECT_THROW(read_dataset(dir / "v.tds"), InvalidInput);  // header checksum first
  EXPECT_THROW(read_dataset(dir / "missing.tds"), IoError);
}

TEST(Dataset, WriterRejectsBadSamples) {
  const auto dir = tmp_dir("bad");
  Writer w(dir / "b.tds");
  Sample s = random_sample(1, 3);
  s.frames[1].dx[7] = std::nanf("");
  EXPECT_THROW(w.add(s), InvalidInput);
  s = random_sample(1, 3);
  s.frames[2] = Field(10, 10);
  EXPECT_THROW(w.add(s), InvalidInput);
  s.frames.clear();
  EXPECT_THROW(w.add(s), InvalidInput);
  EXPECT_EQ(w.count(), 0u);
  EXPECT_THROW(Writer(dir / "no/such/dir/x.tds"), IoError);
}

TEST(Dataset, ResampleKeepsNewestFrame) {
  std::vector<Field> f;
  for (int i = 0; i < 30; ++i) {
    Field x(1, 1);
    x.dx[0] = static_cast<float>(i);
    f.push_back(x);
  }
  const auto r = resample(f, 2);
  ASSERT_EQ(r.size(), 15u);
  EXPECT_EQ(r.front().dx[0], 1.f);
  EXPECT_EQ(r.back().dx[0], 29.f);
  EXPECT_EQ(resample(std::span(f).first(29), 2).back().dx[0], 28.f);
  EXPECT_EQ(resample(f, 1).size(), 30u);
  EXPECT_THROW(resample(f, 0), InvalidInput);
}

TEST(Dataset, ValidationSplitIsStratifiedAndDeterministic) {
  std::vector<Sample> a;
  for (uint64_t i = 0; i < 700; ++i) {
    Sample s;
    s.label = static_cast<EventClass>(i % 7);
    s.split = i % 50 == 0 ? Split::HeldOut : Split::Train;
    s.frames.push_back(Field(1, 1));
    a.push_back(s);
  }
  auto b = a;
  assign_validation_split(a, 42);
  assign_validation_split(b, 42);
  int val[7] = {};
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].split, b[i].split);
    if (i % 50 == 0) {
      EXPECT_EQ(a[i].split, Split::HeldOut);
    }
    if (a[i].split == Split::Validation) ++val[i % 7];
  }
  for (int c = 0; c < 7; ++c) EXPECT_NEAR(val[c], 10, 1) << c;
  auto c = a;
  assign_validation_split(c, 43);
  int differ = 0;
  for (size_t i = 0; i < a.size(); ++i) differ += a[i].split != c[i].split;
  EXPECT_GT(differ, 0);
}

TEST(Dataset, SplitNames) {
  for (Split s : {Split::Train, Split::Validation, Split::HeldOut}) EXPECT_EQ(split_from_name(split_name(s)), s);
  EXPECT_FALSE(split_from_name("test").has_value());
}
