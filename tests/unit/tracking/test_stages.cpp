// Each stage of the tracking library on its own: the marker model, sensor profiles, the lattice tests, calibration,
// the reference, frame tracking, consistency, fill, adoption and the wide search (synthetic frames, synth.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "synth.hpp"
#include "tactile/core/error.hpp"
#include "tactile/tracking/tracking.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {

// The share of the scene's markers with a point of `found` within tol px.
double recall(const std::vector<cv::Point2f>& truth, const std::vector<cv::Point2f>& found, float tol) {
  int hit = 0;
  for (const auto& t : truth) {
    for (const auto& f : found) {
      if (std::hypot(f.x - t.x, f.y - t.y) < tol) {
        ++hit;
        break;
      }
    }
  }
  return truth.empty() ? 0.0 : static_cast<double>(hit) / static_cast<double>(truth.size());
}

MarkerModel model_of(const synth::Scene& s) {
  const cv::Mat img = s.render(synth::none());
  return calibrate(std::vector<cv::Mat>{img}).model;
}

// A marker set at rest on the scene's reference.
MarkerSet set_of(const synth::Scene& s) {
  MarkerSet m;
  m.reset(s.reference, {}, {}, {}, s.radius);
  return m;
}

// `frames` frames of the scene at rest (noise seeds from `seed`) through tracking, consistency and adoption; the
// markers adopted.
int adopt_at_rest(const synth::Scene& s, MarkerSet& set, Adoption& a, int frames, uint64_t seed) {
  const MarkerDetector loc;
  int adopted = 0;
  for (int f = 0; f < frames; ++f) {
    const PaddedFrame frame(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, seed + static_cast<uint64_t>(f)), 2 * s.radius);
    track_markers(frame, set, predict(set), loc);
    check_consistency(set);
    adopted += a.update(frame, set, loc);
  }
  return adopted;
}

}  // namespace

TEST(MarkerModel, ScalesMirrorsAndValidates) {
  synth::Scene s({320, 240}, 3);
  const MarkerModel m = model_of(s);
  EXPECT_NO_THROW(m.validate());
  const MarkerModel big = m.scaled_to({640, 480});
  EXPECT_FLOAT_EQ(big.radius, 2 * m.radius);
  EXPECT_FLOAT_EQ(big.spacing, 2 * m.spacing);
  ASSERT_EQ(big.sites.size(), m.sites.size());
  EXPECT_FLOAT_EQ(big.sites[5].x, 2 * m.sites[5].x);
  EXPECT_NEAR(big.radius_at(2 * m.sites[7]), 2 * m.radius_at(m.sites[7]), 1e-3);
  EXPECT_THROW(m.scaled_to({640, 240}), InvalidInput);  // another aspect ratio: a crop, not a resize
  const MarkerModel mir = m.mirrored();
  EXPECT_NEAR(mir.sites[3].x, 319.f - m.sites[3].x, 1e-4);
  EXPECT_NEAR(mir.radius_at({319.f - 40.f, 100.f}), m.radius_at({40.f, 100.f}), 1e-3);
  MarkerModel bad = m;
  bad.radius = -1;
  EXPECT_THROW(bad.validate(), InvalidInput);
  bad = m;
  bad.radius_max = 0.5f * m.radius;
  EXPECT_THROW(bad.validate(), InvalidInput);
  bad = m;
  bad.sites.push_back({-10.f, 5.f});
  EXPECT_THROW(bad.validate(), InvalidInput);
}

TEST(Profile, RoundTripsThroughYamlAndNamesBadValues) {
  synth::Scene s({320, 240}, 3);
  SensorProfile p;
  p.name = "synthetic \"lab\" sensor";
  p.description = "made by a test";
  p.model = model_of(s);
  p.fps = 30;
  p.grid = GridBounds{20, 300, 30, 210};
  const SensorProfile q = parse_profile(profile_yaml(p), "round trip");
  EXPECT_EQ(q.name, p.name);
  EXPECT_EQ(q.model.image_size, p.model.image_size);
  EXPECT_EQ(q.model.polarity, p.model.polarity);
  EXPECT_EQ(q.model.lattice, p.model.lattice);
  EXPECT_NEAR(q.model.radius, p.model.radius, 1e-3 * p.model.radius);
  EXPECT_NEAR(q.model.spacing, p.model.spacing, 1e-3 * p.model.spacing);
  ASSERT_EQ(q.model.sites.size(), p.model.sites.size());
  EXPECT_NEAR(q.model.sites.back().x, p.model.sites.back().x, 0.05);
  ASSERT_TRUE(q.grid);
  EXPECT_FLOAT_EQ(q.grid->x_max, 300.f);
  EXPECT_NEAR(q.fps, 30.0, 1e-9);
  const auto message = [](const std::string& yaml) {
    try {
      parse_profile(yaml, "inline");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string good = profile_yaml(p);
  EXPECT_NE(message("camera: {width: 320, height: 240}\nmarkers: {radius: 3}\n").find("lattice"), std::string::npos);
  EXPECT_NE(message(good + "colour: red\n").find("colour"), std::string::npos);
  std::string neg = good;
  neg.replace(neg.find("  radius: "), 10, "  radius: -");
  EXPECT_NE(message(neg).find("radius"), std::string::npos);
  EXPECT_NE(message("markers: [").find("YAML"), std::string::npos);
  EXPECT_NE(message("").find("empty"), std::string::npos);
  // Files: written atomically, read back; by name through TACTILE_PROFILE_PATH; a missing name says where it looked.
  const auto dir = std::filesystem::temp_directory_path() / ("tactile_profile_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_profile_file(p, (dir / "lab.yaml").string());
  setenv("TACTILE_PROFILE_PATH", dir.c_str(), 1);
  EXPECT_EQ(load_profile("lab").name, p.name);
  EXPECT_EQ(load_profile((dir / "lab.yaml").string()).name, p.name);
  try {
    load_profile("no-such-sensor");
    ADD_FAILURE() << "a missing profile was found";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_profile_file((dir / "absent.yaml").string()), IoError);
  unsetenv("TACTILE_PROFILE_PATH");
  std::filesystem::remove_all(dir);
}

TEST(Profile, ShippedProfilesAreValid) {
  // The profiles in deploy/profiles (found by name from the build tree) parse and validate.
  for (const char* name : {"fingervision-sim-640", "fingervision-sim-320", "fingervision-real", "gelsight-mini"}) {
    SensorProfile p;
    ASSERT_NO_THROW(p = load_profile(name)) << name;
    EXPECT_GT(p.model.markers(), 20u) << name;
    EXPECT_NO_THROW(p.validate()) << name;
  }
  EXPECT_EQ(load_profile("fingervision-sim-640").model.image_size, cv::Size(640, 480));
}

TEST(Lattice, MeasuresSpacingAndKind) {
  std::vector<cv::Point2f> square, hex;
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 10; ++c) {
      square.emplace_back(20.f + 30.f * static_cast<float>(c), 15.f + 25.f * static_cast<float>(r));
      hex.emplace_back(20.f + 30.f * static_cast<float>(c) + (r % 2 ? 15.f : 0.f),
                       15.f + 30.f * std::sqrt(3.f) / 2.f * static_cast<float>(r));
    }
  }
  const LatticeShape sq = measure_lattice(square);
  EXPECT_EQ(sq.kind, LatticeKind::Square);
  EXPECT_NEAR(sq.spacing, 25.f, 0.1f);
  EXPECT_NEAR(std::abs(sq.basis[0].x), 30.f, 0.5f);
  EXPECT_NEAR(std::abs(sq.basis[1].y), 25.f, 0.5f);
  const LatticeShape hx = measure_lattice(hex);
  EXPECT_EQ(hx.kind, LatticeKind::Hexagonal);
  EXPECT_NEAR(hx.spacing, 30.f, 0.1f);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.f, 300.f);
  std::vector<cv::Point2f> scatter;
  for (int i = 0; i < 80; ++i) scatter.emplace_back(u(rng), u(rng));
  EXPECT_EQ(measure_lattice(scatter).kind, LatticeKind::Irregular);
  // Spots scattered among the square lattice do not change its step.
  std::vector<cv::Point2f> mixed = square;
  std::vector<float> w(square.size(), 1.f);
  for (int i = 0; i < 30; ++i) mixed.emplace_back(u(rng), 0.7f * u(rng)), w.push_back(0.3f);
  EXPECT_NEAR(lattice_step(mixed, w), 25.f, 1.f);
}

TEST(Lattice, SelectionDropsSpotsBesideMarkersAndFindsHoles) {
  // A square lattice of candidates, spots of the scene (better correlated) beside some markers and in cell centres,
  // and holes: the lattice's sites win, the spots go; the holes are where markers are missing.
  std::vector<Candidate> c;
  const auto add = [&](cv::Point2f p, float score) {
    Candidate k;
    k.detection.position = p;
    k.detection.score = score;
    k.detection.contrast = 60.f;
    k.scale = 3.f;
    c.push_back(k);
  };
  std::vector<cv::Point2f> truth;
  for (int r = 0; r < 7; ++r) {
    for (int q = 0; q < 9; ++q) {
      if ((r == 3 && q == 4) || (r == 5 && q == 2)) continue;  // holes
      truth.emplace_back(20.f + 25.f * static_cast<float>(q), 20.f + 25.f * static_cast<float>(r));
      add(truth.back(), 0.85f);
    }
  }
  add({20.f + 25.f * 2 + 9.f, 20.f + 25.f * 2 + 2.f}, 0.99f);    // beside a marker, closer than the lattice allows
  add({20.f + 25.f * 6 + 12.5f, 20.f + 25.f * 1 + 12.5f}, 0.99f);  // a cell's centre
  const std::array<cv::Point2f, 2> basis{cv::Point2f{25.f, 0.f}, cv::Point2f{0.f, 25.f}};
  const auto kept = select_on_lattice(c, [](cv::Point2f) { return 25.f; }, {}, &basis);
  std::vector<cv::Point2f> pos;
  for (size_t i : kept) pos.push_back(c[i].detection.position);
  for (const auto& p : pos) {
    if (recall({p}, truth, 0.5f) == 0.0) std::printf("kept a spot at (%.1f, %.1f)\n", p.x, p.y);
  }
  EXPECT_EQ(pos.size(), truth.size());
  EXPECT_DOUBLE_EQ(recall(truth, pos, 0.5f), 1.0);
  const auto holes = missing_sites(pos, [](cv::Point2f) { return 25.f; }, {260, 200}, 0.f);
  EXPECT_DOUBLE_EQ(recall({{20.f + 25.f * 4, 20.f + 25.f * 3}, {20.f + 25.f * 2, 20.f + 25.f * 5}}, holes, 1.f), 1.0);
}

TEST(Calibration, MeasuresTheMarkersOfEachSizeAndPolarity) {
  for (cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)}) {
    synth::Scene s(size, 11);
    std::vector<cv::Mat> frames;
    for (int f = 0; f < 4; ++f) frames.push_back(s.render(synth::none(), {4 * f, 3 * f}, 1.f, 0.6f, 2.f, 50 + f));
    const Calibration cal = calibrate(frames);
    const MarkerModel& m = cal.model;
    EXPECT_EQ(m.polarity, Polarity::Dark) << size;
    EXPECT_EQ(m.lattice, LatticeKind::Square) << size;
    EXPECT_NEAR(m.radius, s.radius, 0.2f * s.radius) << size;
    EXPECT_NEAR(m.spacing, 35.f * static_cast<float>(size.width) / 640.f, 0.08f * m.spacing) << size;
    EXPECT_GE(recall(s.reference, m.sites, 1.f), 0.93) << size;
    int spots = 0;
    for (const auto& p : m.sites) {
      if (recall({p}, s.reference, 1.f) == 0.0) ++spots, std::printf("%dx%d: a site off the markers at (%.1f, %.1f)\n", size.width, size.height, p.x, p.y);
    }
    EXPECT_LE(spots, 3) << size;
    EXPECT_GT(m.gel.area(), 0.5 * size.area()) << size;
    // Bright markers: the negative of the frames.
    std::vector<cv::Mat> neg;
    for (const auto& f : frames) neg.push_back(255 - f);
    const Calibration bright = calibrate(neg);
    EXPECT_EQ(bright.model.polarity, Polarity::Bright) << size;
    EXPECT_GE(recall(s.reference, bright.model.sites, 1.f), 0.9) << size;
  }
  // Nothing like markers: a clear error naming what was seen.
  cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  cv::line(flat, {10, 10}, {300, 200}, cv::Scalar(20), 3);
  try {
    calibrate(std::vector<cv::Mat>{flat});
    ADD_FAILURE() << "calibrated on no markers";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("markers"), std::string::npos) << e.what();
  }
  EXPECT_THROW(calibrate(std::vector<cv::Mat>{}), InvalidInput);
  EXPECT_THROW(calibrate(std::vector<cv::Mat>{flat, cv::Mat(100, 100, CV_8UC1)}), InvalidInput);
}

TEST(Reference, OneFrameIsEnoughAndSteadinessIsRelative) {
  synth::Scene s({320, 240}, 5);
  const MarkerModel m = model_of(s);
  const DetectorOptions lo;
  // One frame.
  {
    ReferenceOptions o;
    o.frames = 1;
    ReferenceBuilder b(m, o, lo);
    ASSERT_TRUE(b.add(PaddedFrame(s.render(synth::none()), m.radius_max)));
    EXPECT_GE(recall(s.reference, b.result().positions, 0.5f), 0.93);
    EXPECT_FALSE(b.result().quality.poor) << b.result().quality.summary();
  }
  // The gel sliding 1 px per frame (a contact going on) while the reference is taken: every marker moves, none is
  // dropped for it, and the tracking goes on from the last frame's positions.
  {
    ReferenceBuilder b(m, {}, lo);
    const auto slide = [](int f) {
      return [f](cv::Point2f) { return cv::Point2f(1.f * static_cast<float>(f), 0.5f * static_cast<float>(f)); };
    };
    bool done = false;
    for (int f = 0; f < 3 && !done; ++f) done = b.add(PaddedFrame(s.render(slide(f), {}, 1.f, 0.6f, 2.f, 7 + f), m.radius_max));
    ASSERT_TRUE(done);
    std::printf("sliding gel: %zu reference markers of %zu\n", b.result().positions.size(), s.reference.size());
    // The reference is the gel as the last reference frame saw it (the field starts at zero there).
    EXPECT_GE(recall(s.positions(slide(2)), b.result().current, 0.5f), 0.85);
    EXPECT_GE(recall(s.positions(slide(2)), b.result().positions, 0.5f), 0.85);
  }
  // Half the markers hidden: flagged poor (never silently), and used after the attempts.
  {
    std::vector<uint8_t> hidden(s.reference.size(), 0);
    for (size_t i = 0; i < hidden.size(); ++i) hidden[i] = s.reference[i].x < 170.f;
    ReferenceBuilder b(m, {}, lo);
    bool done = false;
    int frames = 0;
    while (!done && frames < 40) done = b.add(PaddedFrame(s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 9, hidden), m.radius_max)), ++frames;
    ASSERT_TRUE(done);
    EXPECT_TRUE(b.result().quality.poor);
    EXPECT_LT(b.result().quality.coverage, 0.7f);
    EXPECT_NE(b.result().quality.summary().find("poor"), std::string::npos);
  }
  EXPECT_THROW(ReferenceBuilder(m, {}, lo).add(PaddedFrame(cv::Mat(120, 160, CV_8UC1, cv::Scalar(9)), 3.f)),
               InvalidInput);
}

TEST(Reference, DropsSpotsOfAMovingScene) {
  // Dark dots of the scene that move across a still gel move relative to the markers around them.
  synth::Scene s({320, 240}, 5, false);
  const MarkerModel m = model_of(s);
  ReferenceBuilder b(m, {}, {});
  bool done = false;
  for (int f = 0; f < 3 && !done; ++f) {
    cv::Mat img = s.render(synth::none(), {}, 1.f, 0.6f, 2.f, 3 + f);
    for (int k = 0; k < 6; ++k) {  // spots between markers, 2 px per frame
      cv::circle(img, cv::Point(40 + 45 * k + 2 * f, 60 + 20 * k % 120), 3, cv::Scalar(12), -1, cv::LINE_AA);
    }
    done = b.add(PaddedFrame(img, m.radius_max));
  }
  ASSERT_TRUE(done);
  int spurious = 0;
  for (const auto& p : b.result().positions) spurious += recall({p}, s.reference, 1.f) == 0.0;
  EXPECT_EQ(spurious, 0);
  EXPECT_GE(recall(s.reference, b.result().positions, 0.5f), 0.9);
}

TEST(FrameTracking, FollowsShearAndKeepsIdentities) {
  synth::Scene s({320, 240}, 8);
  MarkerSet set = set_of(s);
  const MarkerDetector loc;
  // A shear growing 1.5 px per frame for 8 frames, then a jump of a third of a spacing in one frame (the release).
  float shift = 0.f;
  for (int f = 1; f <= 9; ++f) {
    shift += f < 9 ? 1.5f : 6.f;
    const auto motion = [shift](cv::Point2f) { return cv::Point2f(shift, 0.3f * shift); };
    const auto c = track_markers(PaddedFrame(s.render(motion, {}, 1.f, 0.6f, 2.f, 20 + f), 2 * s.radius), set,
                                 predict(set), loc);
    fill_missing(set);
    check_consistency(set);
    const auto truth = s.positions(motion);
    int near = 0;
    for (size_t i = 0; i < set.size(); ++i) near += set.tracked[i] && std::hypot(set.position[i].x - truth[i].x,
                                                                                set.position[i].y - truth[i].y) < 1.f;
    EXPECT_GE(c.found, static_cast<int>(0.9 * static_cast<double>(set.size()))) << "frame " << f;
    EXPECT_GE(near, c.found - 5) << "frame " << f;  // found means found at its own marker (scene clutter: ~1 px)
  }
  EXPECT_THROW(track_markers(PaddedFrame(s.render(synth::none()), 6.f), set, std::vector<cv::Point2f>(3), loc),
               InvalidInput);
}

TEST(Consistency, ReplacesOutliersLosesFarTracksAndBoundsTheReach) {
  synth::Scene s({320, 240}, 8, false);
  MarkerSet set = set_of(s);
  // Marker 40 is 1.5 px off its neighbours (pulled by the scene), marker 80 a third of a spacing off (left for a spot
  // of the scene), marker 120 two spacings from its rest (slid down the lattice).
  set.position[40] += cv::Point2f(1.5f, 0.f);
  set.position[80] += cv::Point2f(0.f, 6.f);
  set.position[120] += cv::Point2f(36.f, 0.f);
  const int beyond = drop_beyond_reach(set);
  EXPECT_EQ(beyond, 1);
  EXPECT_FALSE(set.tracked[120]);
  fill_missing(set);
  EXPECT_LT(std::hypot(set.position[120].x - s.reference[120].x, set.position[120].y - s.reference[120].y), 0.5f);
  const ConsistencyCounts c = check_consistency(set);
  EXPECT_EQ(set.checks[40].check, MarkerCheck::Replaced);
  EXPECT_LT(std::hypot(set.field_position[40].x - s.reference[40].x, set.field_position[40].y - s.reference[40].y), 0.5f);
  EXPECT_EQ(set.checks[80].check, MarkerCheck::Lost);
  EXPECT_FALSE(set.tracked[80]);
  EXPECT_EQ(c.lost, 1);
  // The far track bends its neighbours' fits, so they may be replaced beside it; markers three spacings away are not.
  int away = 0, untouched = 0;
  for (size_t i = 0; i < set.size(); ++i) {
    const auto far_from = [&](size_t k) {
      return std::hypot(s.reference[i].x - s.reference[k].x, s.reference[i].y - s.reference[k].y) > 3.f * set.median_spacing;
    };
    if (!far_from(40) || !far_from(80) || !far_from(120)) continue;
    ++away;
    untouched += set.checks[i].check == MarkerCheck::Tracked && set.field_position[i] == s.reference[i];
  }
  EXPECT_EQ(untouched, away);
  EXPECT_LT(c.outliers, 20);
  ConsistencyOptions bad;
  bad.lost_fraction = -1;
  EXPECT_THROW(check_consistency(set, bad), InvalidInput);
}

TEST(Adoption, JoinsMarkersHiddenWhileTheReferenceWasTaken) {
  synth::Scene s({320, 240}, 12, false);
  const MarkerModel m = model_of(s);
  MarkerSet set;
  std::vector<cv::Point2f> ref;
  std::vector<size_t> hidden_ids;
  for (size_t i = 0; i < s.reference.size(); ++i) {
    if (i % 17 == 5) {
      hidden_ids.push_back(i);
    } else {
      ref.push_back(s.reference[i]);
    }
  }
  set.reset(ref, {}, {}, {}, s.radius);
  Adoption a;
  a.reset(set, m);
  EXPECT_GE(a.holes(), hidden_ids.size());
  const int adopted = adopt_at_rest(s, set, a, 4, 30);
  EXPECT_EQ(adopted, static_cast<int>(hidden_ids.size()));
  for (size_t k : hidden_ids) {
    EXPECT_DOUBLE_EQ(recall({s.reference[k]}, set.reference, 0.4f), 1.0) << "marker " << k;
  }
}

TEST(Adoption, JoinsARowTheGelRegionMissedOnlyInCompany) {
  // The model's gel region leaves out the lattice's leftmost column (measured on frames where it was pressed out of
  // shape): those markers, seen steadily, are adopted together - but not where fewer of them are steady together
  // than outside_together (a spot of the scene past a gel's edge is rarely in company).
  synth::Scene s({320, 240}, 12, false);
  MarkerModel m = model_of(s);
  float x_min = 1e9f;
  for (const auto& p : s.reference) x_min = std::min(x_min, p.x);
  const float cut = x_min + 0.5f * m.spacing;
  std::vector<cv::Point2f> ref, column;
  for (const auto& p : s.reference) (p.x < cut ? column : ref).push_back(p);
  ASSERT_GE(column.size(), 4u);
  std::vector<cv::Point2f> inner;
  for (const auto& p : m.gel.polygon) inner.emplace_back(std::max(p.x, cut), p.y);
  m.gel.polygon = inner;
  for (const auto& p : column) ASSERT_FALSE(m.gel.contains(p)) << p;
  const auto run = [&](int together) {
    MarkerSet set;
    set.reset(ref, {}, {}, {}, s.radius);
    AdoptionOptions o;
    o.outside_together = together;
    Adoption a(o);
    a.reset(set, m);
    const int adopted = adopt_at_rest(s, set, a, 8, 50);
    return std::make_pair(adopted, set.reference);
  };
  const auto [adopted, reference] = run(3);
  EXPECT_GE(adopted, static_cast<int>(column.size()) - 1);
  EXPECT_GE(recall(column, reference, 0.4f), 0.75);
  EXPECT_EQ(run(static_cast<int>(column.size()) + 5).first, 0);
}

TEST(WideSearch, FindsAMarkerFarFromItsNeighboursFit) {
  // The state the stages leave a marker in under a sharp tip: untracked, placed at its neighbours' fit, they all
  // tracked, moved, and off their own fits by 3 px (a steep field). Its marker is 7 px from the fit, out of the
  // tracking's reach: the wide search follows it and, after `frames` frames, takes it as the track.
  synth::Scene s({640, 480}, 13, false);
  const size_t tip = 97;
  std::vector<cv::Point2f> u(s.reference.size(), cv::Point2f(4.f, 0.f));
  u[tip] = {4.f + 6.f, 3.5f};
  const auto motion = synth::per_marker(s, u, {4.f, 0.f});
  const auto state = [&] {
    MarkerSet set = set_of(s);
    for (size_t i = 0; i < set.size(); ++i) {
      set.position[i] = set.previous[i] = set.field_position[i] = s.reference[i] + cv::Point2f(4.f, 0.f);
      set.checks[i].residual = 3.f;
    }
    set.tracked[tip] = 0;
    return set;
  };
  MarkerSet set = state();
  const MarkerDetector loc;
  WideSearch w;
  int taken = 0;
  for (int f = 0; f < 3; ++f) {
    const PaddedFrame frame(s.render(motion, {}, 1.f, 0.6f, 2.f, 40 + f), 2 * s.radius);
    taken += w.update(frame, set, loc);
    if (f < 2) {
      EXPECT_FALSE(set.tracked[tip]) << "taken after " << f + 1 << " frames";
      set.tracked[tip] = 0;
    }
  }
  EXPECT_EQ(taken, 1);
  ASSERT_TRUE(set.tracked[tip]);
  const cv::Point2f want = s.reference[tip] + u[tip];
  EXPECT_LT(std::hypot(set.position[tip].x - want.x, set.position[tip].y - want.y), 0.3f);
  // Where the neighbours agree with their fits (no steep field), a blob that far is not the marker: never taken.
  MarkerSet flat = state();
  for (auto& c : flat.checks) c.residual = 0.05f;
  WideSearch w2;
  int taken2 = 0;
  for (int f = 0; f < 4; ++f) taken2 += w2.update(PaddedFrame(s.render(motion, {}, 1.f, 0.6f, 2.f, 50 + f), 12.f), flat, loc);
  EXPECT_EQ(taken2, 0);
}
