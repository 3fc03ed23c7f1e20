// The tracker on real footage (../shared/data/real), the figures in one run (by hand):
//   bin/real_tracking fingervision [none|upscale|mirror] [auto|PROFILE]
//       the FingerVision clip against its hand-marked frames (tests/fixtures/real/fingervision-cam1_0002.yaml): the
//       marked markers in the reference, tracked in >= 95 % of the frames, the largest field value, the inner grid's
//       drift while the gel is untouched
//   bin/real_tracking gelsight DIR [auto|PROFILE]
//       every *.avi of DIR (the shared 46, or the fetched dataset's training videos): the reference against OpenCV's
//       blob detector on the same frame, the inner grid's mean field against OpenCV's Lucas-Kanade flow
// With TACTILE_REAL_PNG=DIR, a picture of each reference (the markers drawn) goes there.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "../../unit/tracking/real_eval.hpp"
#include "tactile/tracking/profile.hpp"
#include "tactile/tracking/visualize.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {

PipelineOptions options_for(const std::string& profile) {
  PipelineOptions o;
  if (profile != "auto") o.profile = load_profile(profile);
  if (const char* e = std::getenv("REAL_CAL_FRAMES")) o.tracker.calibration_frames = std::atoi(e);
  if (const char* e = std::getenv("REAL_ADOPT_RAYS")) o.tracker.adoption.clean_edge_rays = std::atoi(e);
  if (const char* e = std::getenv("REAL_REF_MOVING_FRAC")) o.tracker.reference.moving_motion_fraction = static_cast<float>(std::atof(e));
  if (const char* e = std::getenv("REAL_REF_MOVING")) o.tracker.reference.moving_relative_motion = static_cast<float>(std::atof(e));
  if (const char* e = std::getenv("REAL_ADOPT_GEL")) o.tracker.adoption.gel_margin = static_cast<float>(std::atof(e));
  if (const char* e = std::getenv("REAL_ADOPT_RMS")) o.tracker.adoption.clean_edge_rms = static_cast<float>(std::atof(e));
  return o;
}

void save_reference_picture(const std::string& name, const cv::Mat& frame, const std::vector<cv::Point2f>& pos) {
  const char* dir = std::getenv("TACTILE_REAL_PNG");
  if (!dir) return;
  cv::Mat img = frame.clone();
  const float k = img.cols < 480 ? 2.f : 1.f;
  if (k != 1.f) cv::resize(img, img, {}, k, k, cv::INTER_CUBIC);
  std::vector<cv::Point2f> p;
  for (const auto& q : pos) p.push_back(q * k);
  draw_markers(img, p, {}, {}, 4);
  cv::imwrite(std::string(dir) + "/" + name + ".png", img);
}

// The stretches of the clip where nothing touches the gel (by eye).
const std::vector<std::pair<int, int>> kUntouched = {{0, 1600}, {2700, 2931}};

int fingervision(real::Transform tf, const std::string& profile) {
  const auto marks = real::read_fixture(std::string(TACTILE_SOURCE_DIR_DEFAULT) +
                                        "/tests/fixtures/real/fingervision-cam1_0002.yaml");
  std::vector<cv::Mat> frames = real::read_video(real::data_dir() + "/fingervision/cam1_0002.m4v");
  const cv::Size original = frames.front().size();
  for (auto& f : frames) f = real::apply(f, tf);
  const auto s = real::score_fingervision(frames, marks, tf, original, options_for(profile), kUntouched);
  std::printf("FingerVision clip %s (%dx%d), %s: reference at frame %d, %s\n", real::transform_name(tf),
              frames.front().cols, frames.front().rows, profile.c_str(), s.reference_frame, s.quality.summary().c_str());
  for (const auto& m : s.marked) {
    std::printf("  frame %d: %zu marked, %d in the reference, %d tracked there\n", m.index, m.marked, m.in_reference,
                m.tracked);
  }
  if (s.reference_frame >= 0) {
    save_reference_picture(std::string("fingervision_") + (tf == real::Transform::Upscale ? "upscaled"
                                                           : tf == real::Transform::Mirror ? "mirrored" : "recorded"),
                           frames[static_cast<size_t>(s.reference_frame)], s.reference);
  }
  std::printf("  %d of %d marked markers tracked in >= 95 %% of the frames; largest field value %.2f px; inner grid "
              "drift while untouched %.2f px; %d of %d frames ok\n",
              s.steady, s.held, s.largest, s.drift, s.ok_frames, s.frames);
  std::printf("  (targets: >= 23 in the reference, >= 90 %% tracked so, no field value above 40 px, drift < 1.5 px)\n");
  return 0;
}

int gelsight(const std::string& dir, const std::string& profile) {
  std::vector<std::string> videos;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".avi") videos.push_back(e.path().string());
  }
  std::sort(videos.begin(), videos.end());
  const PipelineOptions o = options_for(profile);
  int recall_ok = 0, motion_videos = 0, motion_ok = 0;
  std::vector<double> recalls;
  for (const auto& v : videos) {
    const std::string name = std::filesystem::path(v).stem().string();
    const auto s = real::score_gelsight(real::read_video(v), o);
    recalls.push_back(s.recall);
    if (s.reference_frame < 0) {
      std::printf("%-48s no reference\n", name.c_str());
      continue;
    }
    recall_ok += s.recall >= 0.9;
    motion_videos += s.moving();
    motion_ok += s.follows();
    save_reference_picture("gelsight_" + name, s.frame, s.positions);
    std::string axes;
    for (int a = 0; a < 2; ++a) {
      char b[64];
      if (s.range[a] > 0.3) {
        std::snprintf(b, sizeof b, " %s r %.3f (range %.1f px)", a ? "y" : "x", s.r[a], s.range[a]);
      } else {
        std::snprintf(b, sizeof b, " %s still (%.2f px)", a ? "y" : "x", s.range[a]);
      }
      axes += b;
    }
    std::printf("%-48s %3zu frames, reference %2zu markers, blobs %2zu, held %2d (%.0f %%);%s\n", name.c_str(),
                s.frames, s.reference_markers, s.blobs, s.held, 100.0 * s.recall, axes.c_str());
  }
  std::sort(recalls.begin(), recalls.end());
  std::printf("%zu videos: the reference holds >= 90 %% of the blobs in %d (%.1f %%; target >= 95 %%), median %.1f %%; "
              "Lucas-Kanade r >= 0.9 on every moving axis in %d of %d videos that move (%.1f %%)\n",
              videos.size(), recall_ok, 100.0 * recall_ok / std::max<size_t>(1, videos.size()),
              recalls.empty() ? 0.0 : 100.0 * recalls[recalls.size() / 2], motion_ok, motion_videos,
              100.0 * motion_ok / std::max(1, motion_videos));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string what = argc > 1 ? argv[1] : "fingervision";
    if (what == "fingervision") {
      const std::string t = argc > 2 ? argv[2] : "none";
      const real::Transform tf = t == "upscale" ? real::Transform::Upscale : t == "mirror" ? real::Transform::Mirror
                                                                                            : real::Transform::None;
      return fingervision(tf, argc > 3 ? argv[3] : "auto");
    }
    if (what == "gelsight" && argc > 2) return gelsight(argv[2], argc > 3 ? argv[3] : "auto");
    std::fprintf(stderr, "usage: real_tracking fingervision [none|upscale|mirror] [auto|PROFILE]\n"
                         "       real_tracking gelsight DIR [auto|PROFILE]\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "real_tracking: %s\n", e.what());
    return 1;
  }
}
