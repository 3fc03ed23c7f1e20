#include "scratch.hpp"
#include "tactile/dataset/csv.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "tactile/core/error.hpp"

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::dataset;

namespace {

// The real FingerVision recordings (../shared/data/fv_raspi beside the checkout); TACTILE_FV_RASPI overrides.
fs::path real_dir() {
  if (const char* e = std::getenv("TACTILE_FV_RASPI")) return e;
  const char* src = std::getenv("TACTILE_SOURCE_DIR");
  return fs::path(src != nullptr ? src : ".") / ".." / "shared" / "data" / "fv_raspi";
}

fs::path tmp_dir(const std::string& name) { return tactile::test::scratch_dir(name, "tactile-csv-test"); }

std::string gunzip(const fs::path& p) {
  gzFile g = gzopen(p.c_str(), "rb");
  std::string out;
  char buf[65536];
  int n;
  while ((n = gzread(g, buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(n));
  gzclose(g);
  return out;
}

}  // namespace

TEST(AuthorsCsv, ReadsEveryRealRecording) {
  const fs::path dir = real_dir();
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real recordings at " << dir;
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".gz") continue;
    const auto frames = read_authors_csv(e.path());
    ASSERT_EQ(frames.size(), 30u) << e.path();
    double sum = 0;
    float peak = 0;
    for (const auto& f : frames) {
      ASSERT_EQ(f.rows, 30);
      ASSERT_EQ(f.cols, 30);
      for (size_t k = 0; k < f.size(); ++k) {
        const float m = std::hypot(f.dx[k], f.dy[k]);
        sum += m;
        peak = std::max(peak, m);
      }
    }
    const double mean = sum / (30.0 * 900.0);
    // platform.md: mean |d| 0.07-0.10 px, per-frame max 0.4-1.0 px on these recordings.
    EXPECT_GT(mean, 0.03) << e.path();
    EXPECT_LT(mean, 0.2) << e.path();
    EXPECT_LT(peak, 2.0f) << e.path();
    ++files;
  }
  EXPECT_EQ(files, 11);
}

TEST(AuthorsCsv, FirstValuesOfARealFileAreWhereTheLayoutSays) {
  const fs::path f = real_dir() / "0_0.csv.gz";
  if (!fs::exists(f)) GTEST_SKIP() << "no " << f;
  const auto frames = read_authors_csv(f);
  // Row "0,0.0306204179638,0.0116744541293,..." is dX of cell 0 in frames 0 and 1; row 900 is dY of cell 0.
  EXPECT_FLOAT_EQ(frames[0].dx[0], 0.0306204179638f);
  EXPECT_FLOAT_EQ(frames[1].dx[0], 0.0116744541293f);
  EXPECT_FLOAT_EQ(frames[0].dx[1], 0.0372235733404f);
  EXPECT_FLOAT_EQ(frames[0].dy[0], 0.00989594633362f);
  EXPECT_FLOAT_EQ(frames[1].dy[0], 0.017092358142f);
}

TEST(AuthorsCsv, RealFileRoundTripsExactlyThroughExport) {
  const fs::path f = real_dir() / "2_1.csv.gz";
  if (!fs::exists(f)) GTEST_SKIP() << "no " << f;
  const auto frames = read_authors_csv(f);
  const auto dir = tmp_dir("rt");
  write_authors_csv(dir / "x.csv.gz", frames);
  write_authors_csv(dir / "x.csv", frames);
  EXPECT_EQ(read_authors_csv(dir / "x.csv.gz"), frames);
  EXPECT_EQ(read_authors_csv(dir / "x.csv"), frames);
}

TEST(AuthorsCsv, ImportsTheRealFolderWithLabelsFromFileNames) {
  const fs::path dir = real_dir();
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real recordings at " << dir;
  const auto samples = import_authors_folder(dir);
  ASSERT_EQ(samples.size(), 11u);
  int per[7] = {};
  for (const auto& s : samples) ++per[static_cast<int>(s.label)];
  EXPECT_EQ(per[0], 3);  // 0_0, 0_1, 0_2: translational slip
  EXPECT_EQ(per[1], 2);
  EXPECT_EQ(per[2], 5);
  EXPECT_EQ(per[3], 1);
  EXPECT_EQ(samples.front().object, "0_0.csv.gz");
  // Export into the authors' folder layout and import again: labels now come from the folder names.
  const auto out = tmp_dir("export");
  const auto files = export_authors_folder(out, samples);
  EXPECT_EQ(files.size(), 11u);
  EXPECT_TRUE(fs::exists(out / "2" / "4.csv.gz"));
  const auto again = import_authors_folder(out);
  ASSERT_EQ(again.size(), 11u);
  int per2[7] = {};
  for (const auto& s : again) ++per2[static_cast<int>(s.label)];
  for (int c = 0; c < 7; ++c) EXPECT_EQ(per[c], per2[c]);
}

TEST(AuthorsCsv, MalformedTextNamesFileAndLine) {
  Field f(2, 2);
  f.dx = {1, 2, 3, 4};
  f.dy = {5, 6, 7, 8};
  std::vector<Field> frames = {f, f, f};
  const std::string good = format_authors_csv(frames);
  EXPECT_EQ(parse_authors_csv(good, "g", 2, 2), frames);
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    try {
      parse_authors_csv(text, "bad.csv", 2, 2);
      FAIL() << "accepted: " << needle;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos) << e.what();
    }
  };
  expect_error(good.substr(0, good.size() / 2), "");                       // truncated mid-row or rows missing
  expect_error(good.substr(0, good.rfind('\n', good.size() - 2) + 1), "data rows");  // last row missing
  expect_error("0,1,2\n" + good.substr(good.find('\n') + 1), "header");
  std::string t = good;
  t.replace(t.find(",2,2,2"), 6, ",2,x,2");
  expect_error(t, ":3:");
  t = good;
  t.replace(t.find(",3,3,3"), 6, ",3,3");
  expect_error(t, "values");
  t = good;
  t.replace(t.find(",4,4,4"), 6, ",4,inf,4");
  expect_error(t, "finite");
  EXPECT_THROW(read_authors_csv("/nonexistent/file.csv"), IoError);
}

TEST(AuthorsCsv, TruncatedGzipIsAnError) {
  const fs::path f = real_dir() / "3_0.csv.gz";
  if (!fs::exists(f)) GTEST_SKIP() << "no " << f;
  std::ifstream in(f, std::ios::binary);
  std::string b{std::istreambuf_iterator<char>(in), {}};
  const auto dir = tmp_dir("gz");
  {
    std::ofstream out(dir / "cut.csv.gz", std::ios::binary);
    out << b.substr(0, b.size() / 2);
  }
  EXPECT_THROW(read_authors_csv(dir / "cut.csv.gz"), InvalidInput);
  EXPECT_EQ(gunzip(f).size() > 100000, true);
}
