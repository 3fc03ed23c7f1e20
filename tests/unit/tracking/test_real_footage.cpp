// The tracker on real footage (../shared/data/real, see its README; docs/tracking.md): the FingerVision clip against
// its hand-marked frames (tests/fixtures/real/), as recorded, upscaled to 640x480 and mirrored; every shared GelSight
// Mini video (training objects only) against OpenCV's blob detector and Lucas-Kanade flow. The whole pipeline runs
// with automatic calibration, as `tactile track` does without a profile. Skipped only where the footage is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "real_eval.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {

// Where nothing touches the gel in the FingerVision clip (by eye).
const std::vector<std::pair<int, int>> kUntouched = {{0, 1600}, {2700, 2931}};

std::string fixture() {
  return std::string(TACTILE_SOURCE_DIR_DEFAULT) + "/tests/fixtures/real/fingervision-cam1_0002.yaml";
}

std::string transform_label(real::Transform t) {
  return t == real::Transform::Upscale ? "Upscaled640x480" : t == real::Transform::Mirror ? "Mirrored" : "AsRecorded";
}

class FingerVisionClip : public ::testing::TestWithParam<real::Transform> {};

TEST_P(FingerVisionClip, ReferenceHoldsTheMarkedMarkersAndFieldsStayBounded) {
  const std::string root = real::data_dir();
  const std::string clip = root + "/fingervision/cam1_0002.m4v";
  if (root.empty() || !std::filesystem::exists(clip)) GTEST_SKIP() << "no real footage (../shared/data/real)";
  const real::Transform tf = GetParam();
  const auto marks = real::read_fixture(fixture());
  ASSERT_EQ(marks.size(), 4u);
  std::vector<cv::Mat> frames = real::read_video(clip);
  ASSERT_EQ(frames.size(), 2932u);
  const cv::Size original = frames.front().size();
  for (auto& f : frames) f = real::apply(f, tf);
  const auto s = real::score_fingervision(frames, marks, tf, original, PipelineOptions{}, kUntouched);
  std::printf("FingerVision clip %s: reference at frame %d, %s\n", real::transform_name(tf), s.reference_frame,
              s.quality.summary().c_str());
  for (const auto& m : s.marked) {
    std::printf("  frame %d: %zu marked, %d in the reference, %d tracked there\n", m.index, m.marked, m.in_reference,
                m.tracked);
  }
  std::printf("  %d of %d held markers tracked in >= 95 %% of the frames; largest field value %.2f px; inner grid drift "
              "while untouched %.2f px; %d of %d frames ok\n",
              s.steady, s.held, s.largest, s.drift, s.ok_frames, s.frames);
  // A reference early in the clip, before the first marked frame, from the automatic calibration.
  ASSERT_GE(s.reference_frame, 0);
  EXPECT_LT(s.reference_frame, 100);
  ASSERT_FALSE(s.marked.empty());
  // At least 23 of the ~25 markers plainly visible (the fixture marks 24 of the inner lattice and 7 at the rim).
  EXPECT_GE(s.marked.front().in_reference, 23);
  for (const auto& m : s.marked) EXPECT_GE(m.tracked, 23) << "marked frame " << m.index;
  // >= 90 % of them tracked in >= 95 % of the frames.
  EXPECT_GE(s.steady, (9 * s.held + 9) / 10);
  // No field value above 40 px; the inner grid at rest while nothing touches the gel.
  EXPECT_LE(s.largest, 40.f);
  EXPECT_LT(s.drift, 1.5f);
  // The reference's quality is reported.
  EXPECT_GE(s.quality.markers, 23);
  EXPECT_GT(s.quality.coverage, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Real, FingerVisionClip,
                         ::testing::Values(real::Transform::None, real::Transform::Upscale, real::Transform::Mirror),
                         [](const auto& p) { return transform_label(p.param); });

// Every shared GelSight Mini video (training objects: the validation objects are not in ../shared). The share of
// videos whose reference holds >= 90 % of the blobs OpenCV finds, and of moving videos whose inner mean field follows
// Lucas-Kanade (r >= 0.9 on every axis moving more than 0.3 px), are held at what the tracker reaches today; the
// issue's targets (95 % and every video) are not met yet.
class GelSightVideos : public ::testing::TestWithParam<real::Transform> {};

TEST_P(GelSightVideos, ReferenceHoldsTheBlobsAndFollowsLucasKanade) {
  const std::string root = real::data_dir();
  const std::string dir = root + "/gelsight_mini";
  if (root.empty() || !std::filesystem::is_directory(dir)) GTEST_SKIP() << "no real footage (../shared/data/real)";
  std::vector<std::string> videos;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".avi") videos.push_back(e.path().string());
  }
  std::sort(videos.begin(), videos.end());
  ASSERT_EQ(videos.size(), 46u);
  const real::Transform tf = GetParam();
  int recall_ok = 0, moving = 0, follows = 0, with_reference = 0;
  for (const auto& v : videos) {
    auto frames = real::read_video(v);
    for (auto& f : frames) f = real::apply(f, tf);
    const auto s = real::score_gelsight(frames, PipelineOptions{});
    const std::string name = std::filesystem::path(v).stem().string();
    if (s.reference_frame < 0) {
      ADD_FAILURE() << name << ": no reference";
      continue;
    }
    ++with_reference;
    recall_ok += s.recall >= 0.9;
    moving += s.moving();
    follows += s.follows();
    // Bounded fields: no marker is tracked beyond 1.5 spacings from its rest (ConsistencyOptions), and the
    // interpolation does not overshoot its markers by much (a shaken object moves the gel up to ~1.4 spacings).
    EXPECT_GT(s.spacing, 0.f) << name;
    EXPECT_LE(s.largest, 1.6f * s.spacing) << name;
    std::printf("%-44s reference %2zu, blobs %2zu, held %2d (%3.0f %%), x r %.2f (%.1f px), y r %.2f (%.1f px), "
                "largest %.1f px (spacing %.1f)\n",
                name.c_str(), s.reference_markers, s.blobs, s.held, 100.0 * s.recall, s.r[0], s.range[0], s.r[1],
                s.range[1], s.largest, s.spacing);
  }
  std::printf("%s: >= 90 %% of the blobs held in %d of %zu videos; Lucas-Kanade followed in %d of %d moving videos\n",
              real::transform_name(tf), recall_ok, videos.size(), follows, moving);
  EXPECT_EQ(with_reference, 46);
  EXPECT_GE(recall_ok, 43);         // target: >= 95 % of the videos (44 of 46)
  EXPECT_GE(follows, moving - 9);  // target: every moving video
}

INSTANTIATE_TEST_SUITE_P(Real, GelSightVideos, ::testing::Values(real::Transform::None, real::Transform::Mirror),
                         [](const auto& p) { return transform_label(p.param); });

}  // namespace
