#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "synth.hpp"
#include "tactile/core/error.hpp"
#include "tactile/tracking/grid.hpp"
#include "tactile/tracking/interpolate.hpp"

using namespace tactile;
using namespace tactile::tracking;

TEST(Grid, InsetBoundsFollowTheAuthorsAndScale) {
  const auto g = GridSpec::inset({640, 480});
  EXPECT_EQ(g.rows, 30);
  EXPECT_EQ(g.cols, 30);
  EXPECT_FLOAT_EQ(g.bounds.x_min, 46.f);
  EXPECT_FLOAT_EQ(g.bounds.x_max, 594.f);
  EXPECT_FLOAT_EQ(g.bounds.y_min, 74.f);
  EXPECT_FLOAT_EQ(g.bounds.y_max, 406.f);
  const auto h = GridSpec::inset({320, 240});
  EXPECT_FLOAT_EQ(h.bounds.x_min, 23.f);
  EXPECT_FLOAT_EQ(h.bounds.x_max, 297.f);
  EXPECT_FLOAT_EQ(h.bounds.y_min, 37.f);
  EXPECT_FLOAT_EQ(h.bounds.y_max, 203.f);
  EXPECT_FLOAT_EQ(g.point(0, 0).x, 46.f);
  EXPECT_FLOAT_EQ(g.point(29, 29).y, 406.f);
  EXPECT_NEAR(g.point(0, 1).x - g.point(0, 0).x, 548.f / 29.f, 1e-4);
}

TEST(Grid, RejectsBadSpecs) {
  EXPECT_THROW(GridSpec::inset({0, 480}), InvalidInput);
  EXPECT_THROW(GridSpec::from_bounds({10, 5, 0, 10}), InvalidInput);
  EXPECT_THROW(GridSpec::from_bounds({0, 10, 0, NAN}), InvalidInput);
  EXPECT_THROW(GridSpec::from_bounds({0, 10, 0, 10}, 1, 30), InvalidInput);
  try {
    GridSpec::from_bounds({10, 5, 0, 10});
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("10.0"), std::string::npos) << e.what();
  }
}

namespace {
synth::Scene& scene640() {
  static synth::Scene s({640, 480}, 3, false);
  return s;
}
}  // namespace

TEST(Interpolate, ReproducesAffineMotionExactly) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  const cv::Point2f c(320, 240);
  const float th = 0.03f, k = 0.02f;
  auto motion = [&](cv::Point2f p) {
    const cv::Point2f d = p - c;
    return cv::Point2f(3.5f + (std::cos(th) - 1) * d.x - std::sin(th) * d.y + k * d.x,
                       -1.25f + std::sin(th) * d.x + (std::cos(th) - 1) * d.y + k * d.y);
  };
  const auto cur = s.positions(motion);
  const Field f = interpolate_field(s.reference, cur, {}, grid);
  const Field t = s.truth(motion, grid);
  EXPECT_EQ(f.bounds, grid.bounds);
  EXPECT_LT(synth::rmse(f, t), 1e-3);
}

TEST(Interpolate, DefinitionIsLagrangianAtReferencePositions) {
  // Put a marker exactly on a grid point: the cell must hold that marker's displacement.
  auto& s = scene640();
  auto ref = s.reference;
  const auto grid = GridSpec::inset(s.size);
  ref[100] = grid.point(15, 15);
  std::vector<cv::Point2f> cur = ref;
  cur[100] += cv::Point2f(4.f, -2.f);  // only this marker moves
  const Field f = interpolate_field(ref, cur, {}, grid);
  EXPECT_NEAR(f.x(15, 15), 4.f, 1e-3);
  EXPECT_NEAR(f.y(15, 15), -2.f, 1e-3);
  EXPECT_NEAR(f.x(0, 0), 0.f, 0.05);
}

TEST(Interpolate, SmoothContactFieldIsAccurateAndStableWithMissingMarkers) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  const auto motion = synth::contact({300, 250}, 110, {6, 3}, 0.25f, 0.05f);
  const auto cur = s.positions(motion);
  const Field t = s.truth(motion, grid);
  const Field all = interpolate_field(s.reference, cur, {}, grid);
  EXPECT_LT(synth::rmse(all, t), 0.1);
  // 10 % of the markers missing (and their current positions garbage): still close.
  std::vector<uint8_t> valid(s.reference.size(), 1);
  auto broken = cur;
  std::mt19937 rng(5);
  for (int i = 0; i < 18; ++i) {
    const size_t k = rng() % valid.size();
    valid[k] = 0;
    broken[k] = cv::Point2f(NAN, NAN);
  }
  const Field some = interpolate_field(s.reference, broken, valid, grid);
  EXPECT_LT(synth::rmse(some, t), 0.2);
  for (size_t i = 0; i < some.size(); ++i) ASSERT_TRUE(std::isfinite(some.dx[i]) && std::isfinite(some.dy[i]));
}

TEST(Interpolate, ClassAndFunctionAgreeAndCacheFollowsValidity) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  const auto motion = synth::contact({350, 200}, 90, {-4, 2});
  const auto cur = s.positions(motion);
  FieldInterpolator fi(s.reference, {}, grid);
  EXPECT_EQ(fi.valid_markers(), s.reference.size());
  const Field a = fi.apply(cur);
  const Field b = interpolate_field(s.reference, cur, {}, grid);
  EXPECT_EQ(a, b);
  std::vector<uint8_t> valid(s.reference.size(), 1);
  valid[10] = 0;
  auto cur2 = cur;
  cur2[10] += cv::Point2f(50, 50);  // ignored because invalid
  const Field c = interpolate_field(s.reference, cur2, valid, grid);
  EXPECT_LT(synth::rmse(c, a), 0.05);
  const Field d = interpolate_field(s.reference, cur2, {}, grid);  // valid again: the outlier shows
  EXPECT_GT(synth::rmse(d, a), 0.1);
}

// Leaving markers out per frame (the pipeline leaves out the filled and inconsistent ones) gives the field of an
// interpolator built without them, from the weights built with all of them.
TEST(Interpolate, KnownMaskEqualsWeightsBuiltWithoutTheMarkers) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  const auto motion = synth::contact({350, 200}, 90, {-4, 2});
  auto cur = s.positions(motion);
  std::mt19937 rng(7);
  std::vector<uint8_t> known(s.reference.size(), 1);
  for (size_t i = 0; i < known.size(); ++i) {
    if (rng() % 6 == 0) {
      known[i] = 0;
      cur[i] += cv::Point2f(40, -30);  // ignored: not known
    }
  }
  known[0] = known[1] = known[2] = 0;  // a few at the border too
  const FieldInterpolator all(s.reference, {}, grid);
  const FieldInterpolator without(s.reference, known, grid);
  Field a, b;
  all.apply(cur, known, a);
  without.apply(cur, b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t g = 0; g < a.size(); ++g) {
    EXPECT_NEAR(a.dx[g], b.dx[g], 2e-3) << g;
    EXPECT_NEAR(a.dy[g], b.dy[g], 2e-3) << g;
  }
  // All known, or an empty mask: the plain field.
  std::vector<uint8_t> every(s.reference.size(), 1);
  Field c, d;
  all.apply(cur, every, c);
  all.apply(cur, d);
  EXPECT_EQ(c, d);
  // Fewer than 3 known: the given values.
  std::vector<uint8_t> two(s.reference.size(), 0);
  two[5] = two[50] = 1;
  Field e;
  all.apply(cur, two, e);
  EXPECT_EQ(e, d);
  EXPECT_THROW(all.apply(cur, std::vector<uint8_t>(3, 1), e), InvalidInput);
}

// Markers appended to the reference (adopted by the tracker): the extended weights are those built from scratch.
TEST(Interpolate, ExtendedByMarkersEqualsBuiltFromScratch) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  const auto motion = synth::contact({350, 200}, 90, {-4, 2});
  const auto cur_all = s.positions(motion);
  for (const double smoothing : {0.0, 1e-3}) {
    const InterpolationOptions o{smoothing};
    const size_t n = s.reference.size();
    std::vector<cv::Point2f> ref(s.reference.begin(), s.reference.end() - 3);  // three markers adopted later
    const FieldInterpolator start(ref, {}, grid, o);
    FieldInterpolator one = start.extended(std::vector<cv::Point2f>(s.reference.begin(), s.reference.end() - 1));
    FieldInterpolator ext = one.extended(s.reference);
    const FieldInterpolator fresh(s.reference, {}, grid, o);
    EXPECT_EQ(ext.markers(), n);
    EXPECT_EQ(ext.valid_markers(), n);
    Field a, b;
    ext.apply(cur_all, a);
    fresh.apply(cur_all, b);
    for (size_t g = 0; g < a.size(); ++g) {
      EXPECT_NEAR(a.dx[g], b.dx[g], 1e-3) << g;
      EXPECT_NEAR(a.dy[g], b.dy[g], 1e-3) << g;
    }
    // Leaving markers out still works on the extended weights.
    std::vector<uint8_t> known(n, 1);
    known[n - 1] = known[7] = 0;
    ext.apply(cur_all, known, a);
    FieldInterpolator(s.reference, known, grid, o).apply(cur_all, b);
    for (size_t g = 0; g < a.size(); ++g) EXPECT_NEAR(a.dx[g], b.dx[g], 2e-3) << g;
  }
  // Not a prefix: built from scratch.
  std::vector<cv::Point2f> other(s.reference.begin(), s.reference.end());
  other[0].x += 3;
  const FieldInterpolator start(std::vector<cv::Point2f>(s.reference.begin(), s.reference.end() - 2), {}, grid);
  const auto ext = start.extended(other);
  Field a, b;
  ext.apply(cur_all, a);
  FieldInterpolator(other, {}, grid).apply(cur_all, b);
  EXPECT_EQ(a, b);
}

TEST(Interpolate, FewOrNoMarkers) {
  const auto grid = GridSpec::inset({640, 480});
  std::vector<cv::Point2f> none;
  const Field z = interpolate_field(none, none, {}, grid);
  EXPECT_EQ(z.rows, 30);
  for (float v : z.dx) EXPECT_EQ(v, 0.f);
  std::vector<cv::Point2f> ref = {{100, 100}, {400, 300}};
  std::vector<cv::Point2f> cur = {{102, 101}, {402, 301}};
  const Field two = interpolate_field(ref, cur, {}, grid);
  for (size_t i = 0; i < two.size(); ++i) {
    EXPECT_NEAR(two.dx[i], 2.f, 1e-4);
    EXPECT_NEAR(two.dy[i], 1.f, 1e-4);
  }
  // Collinear markers: the spline is singular; falls back without NaN.
  std::vector<cv::Point2f> line = {{100, 100}, {200, 100}, {300, 100}, {400, 100}};
  std::vector<cv::Point2f> moved = {{101, 100}, {201, 100}, {301, 100}, {401, 100}};
  const Field l = interpolate_field(line, moved, {}, grid);
  for (size_t i = 0; i < l.size(); ++i) {
    ASSERT_TRUE(std::isfinite(l.dx[i]));
    EXPECT_NEAR(l.dx[i], 1.f, 1e-3);
  }
}

TEST(Interpolate, RejectsMismatchedInput) {
  const auto grid = GridSpec::inset({640, 480});
  std::vector<cv::Point2f> ref = {{100, 100}, {400, 300}, {200, 350}};
  std::vector<cv::Point2f> cur = {{100, 100}, {400, 300}};
  EXPECT_THROW(interpolate_field(ref, cur, {}, grid), InvalidInput);
  std::vector<uint8_t> valid = {1, 1};
  EXPECT_THROW(FieldInterpolator(ref, valid, grid), InvalidInput);
  std::vector<cv::Point2f> bad = {{100, 100}, {NAN, 300}, {200, 350}};
  EXPECT_THROW(FieldInterpolator(bad, {}, grid), InvalidInput);
  FieldInterpolator fi(ref, {}, grid);
  EXPECT_THROW(fi.apply(bad), InvalidInput);
  GridSpec broken = grid;
  broken.bounds.x_max = broken.bounds.x_min;
  EXPECT_THROW(FieldInterpolator(ref, {}, broken), InvalidInput);
  EXPECT_THROW(FieldInterpolator(ref, {}, grid, InterpolationOptions{-1.0}), InvalidInput);
}

TEST(Interpolate, SmoothingReducesJitter) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.f, 0.3f);
  auto cur = s.reference;
  for (auto& p : cur) p += cv::Point2f(n(rng), n(rng));
  const Field zero = s.truth(synth::none(), grid);
  const double exact = synth::rmse(interpolate_field(s.reference, cur, {}, grid), zero);
  const double smooth = synth::rmse(interpolate_field(s.reference, cur, {}, grid, {1e-2}), zero);
  EXPECT_LT(smooth, exact);
}

// Extensions chained: markers adopted one or two at a time over an episode (here the lattice's top row and left column
// and two interior markers, 28 in 14 extensions). Each extension's rounding is amplified by the next one's Schur
// complement (without the check in extended(): the system's residual 6e-5 after 4 extensions, affine motion
// reproduced 15,000 px off after 14); the extended weights are checked and rebuilt when off, so every step equals the
// spline built from scratch, also with markers left out.
TEST(Interpolate, ChainedExtensionsEqualBuiltFromScratch) {
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  std::vector<cv::Point2f> ref, later;
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 15; ++c) {
      const auto p = s.reference[static_cast<size_t>(r * 15 + c)];
      (r == 0 || c == 0 || (r == 4 && c == 6) || (r == 7 && c == 9) ? later : ref).push_back(p);
    }
  ASSERT_EQ(later.size(), 28u);
  const auto motion = synth::contact({300, 200}, 90, {-4, 2});
  FieldInterpolator ext(ref, {}, grid);
  for (size_t k = 0; k < later.size(); k += 2) {
    for (size_t j = k; j < k + 2; ++j) ref.push_back(later[(j * 5) % later.size()]);  // in a mixed order
    ext = ext.extended(ref);
    std::vector<cv::Point2f> cur;
    for (const auto& p : ref) cur.push_back(p + motion(p));
    std::vector<uint8_t> known(ref.size(), 1);
    known[3] = known[ref.size() - 1] = 0;
    const FieldInterpolator fresh(ref, {}, grid);
    Field a, b;
    ext.apply(cur, a);
    fresh.apply(cur, b);
    float worst = 0;
    for (size_t g = 0; g < a.size(); ++g)
      worst = std::max({worst, std::abs(a.dx[g] - b.dx[g]), std::abs(a.dy[g] - b.dy[g])});
    ext.apply(cur, known, a);
    fresh.apply(cur, known, b);
    for (size_t g = 0; g < a.size(); ++g)
      worst = std::max({worst, std::abs(a.dx[g] - b.dx[g]), std::abs(a.dy[g] - b.dy[g])});
    EXPECT_LT(worst, 1e-3f) << ref.size() << " markers";
  }
}

TEST(Support, NoExtrapolationFarBeyondTheMeasuredMarkers) {
  // Markers measured on the left half only, under a rotation: the spline carries the rotation across the right half
  // (a displacement growing with the distance); limited to the markers' support, the far cells take what the
  // nearest markers show, the cells inside their hull keep the spline's values.
  const auto& s = scene640();
  const auto grid = GridSpec::inset(s.size);
  const cv::Point2f c(160, 240);
  const float th = 0.05f;
  auto motion = [&](cv::Point2f p) {
    const cv::Point2f d = p - c;
    return cv::Point2f((std::cos(th) - 1) * d.x - std::sin(th) * d.y, std::sin(th) * d.x + (std::cos(th) - 1) * d.y);
  };
  const auto cur = s.positions(motion);
  std::vector<uint8_t> known(s.reference.size(), 0);
  float largest = 0.f, x_max = 0.f;
  for (size_t i = 0; i < known.size(); ++i) {
    known[i] = s.reference[i].x < 300.f;
    if (!known[i]) continue;
    largest = std::max(largest, std::hypot(cur[i].x - s.reference[i].x, cur[i].y - s.reference[i].y));
    x_max = std::max(x_max, s.reference[i].x);
  }
  const Field spline = interpolate_field(s.reference, cur, known, grid);
  Field limited = spline;
  const float spacing = 40.f;
  limit_to_support(limited, s.reference, cur, known, spacing);
  float spline_far = 0.f, limited_far = 0.f;
  int inside_changed = 0;
  for (int r = 0; r < grid.rows; ++r) {
    for (int col = 0; col < grid.cols; ++col) {
      const cv::Point2f p = grid.point(r, col);
      const float a = std::hypot(spline.x(r, col), spline.y(r, col));
      const float b = std::hypot(limited.x(r, col), limited.y(r, col));
      if (p.x > x_max + 1.5f * spacing) spline_far = std::max(spline_far, a), limited_far = std::max(limited_far, b);
      if (p.x < x_max - 1.f && (spline.x(r, col) != limited.x(r, col) || spline.y(r, col) != limited.y(r, col))) {
        ++inside_changed;
      }
    }
  }
  EXPECT_GT(spline_far, 1.5f * largest);  // the spline's extrapolation grows past the markers
  EXPECT_LE(limited_far, largest);        // limited: no more than the markers show
  EXPECT_EQ(inside_changed, 0);
  // Disabled, or too few markers: unchanged; bad sizes and options are named.
  Field same = spline;
  SupportOptions off;
  off.enabled = false;
  limit_to_support(same, s.reference, cur, known, spacing, off);
  EXPECT_EQ(same, spline);
  std::vector<uint8_t> two(known.size(), 0);
  two[0] = two[1] = 1;
  limit_to_support(same, s.reference, cur, two, spacing);
  EXPECT_EQ(same, spline);
  EXPECT_THROW(limit_to_support(same, s.reference, cur, std::vector<uint8_t>(3, 1), spacing), InvalidInput);
  SupportOptions bad;
  bad.ramp = 0.f;
  EXPECT_THROW(limit_to_support(same, s.reference, cur, known, spacing, bad), InvalidInput);
}
