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

int fingervision(real::Transform tf, const std::string& profile) {
  const std::string root = real::data_dir();
  const auto marks = real::read_fixture(std::string(TACTILE_SOURCE_DIR_DEFAULT) +
                                        "/tests/fixtures/real/fingervision-cam1_0002.yaml");
  std::vector<cv::Mat> frames = real::read_video(root + "/fingervision/cam1_0002.m4v");
  const cv::Size original = frames.front().size();
  for (auto& f : frames) f = real::apply(f, tf);
  std::vector<int> keep;
  for (const auto& m : marks) keep.push_back(m.index);
  const real::Run run = real::run(frames, options_for(profile), keep);
  const float scale = tf == real::Transform::Upscale ? 2.f : 1.f;
  std::printf("FingerVision clip %s (%dx%d), %s: reference at frame %d, %s\n", real::transform_name(tf),
              frames.front().cols, frames.front().rows, profile.c_str(), run.reference_frame,
              run.quality.summary().c_str());
  // The reference against the marks of the first marked frame after it (the gel untouched: at rest).
  std::vector<int> held;
  for (size_t k = 0; k < marks.size(); ++k) {
    if (marks[k].index <= run.reference_frame) continue;
    std::vector<cv::Point2f> m;
    for (const auto& p : marks[k].markers) m.push_back(real::apply(p, tf, original));
    const auto by_ref = real::match_marks(m, run.reference, {}, 2.f * scale);
    const auto by_track = real::match_marks(m, run.positions_at[k], run.tracked_at[k], 2.f * scale);
    const int in_ref = static_cast<int>(std::count_if(by_ref.begin(), by_ref.end(), [](int i) { return i >= 0; }));
    const int tracked = static_cast<int>(std::count_if(by_track.begin(), by_track.end(), [](int i) { return i >= 0; }));
    std::printf("  frame %d: %zu marked, %d in the reference, %d tracked there (within %.0f px)\n", marks[k].index,
                m.size(), in_ref, tracked, 2.f * scale);
    if (held.empty()) held = by_ref;
  }
  save_reference_picture(std::string("fingervision_") + (tf == real::Transform::Upscale ? "upscaled" : tf == real::Transform::Mirror ? "mirrored" : "recorded"),
                         frames[static_cast<size_t>(run.reference_frame)], run.reference);
  // Tracked share of each marked marker the reference holds.
  int steady = 0, n = 0;
  for (int i : held) {
    if (i < 0) continue;
    ++n;
    int frames_with = 0, tracked = 0;
    for (const auto& row : run.tracked) {
      if (row.size() <= static_cast<size_t>(i)) continue;
      ++frames_with;
      tracked += row[static_cast<size_t>(i)];
    }
    steady += frames_with && tracked >= 0.95 * frames_with;
  }
  float largest = 0.f;
  for (float v : run.largest) largest = std::max(largest, v);
  // Drift of the inner grid's mean field where nothing touches the gel.
  float drift = 0.f;
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{run.reference_frame, 1600}, {2700, 2931}}) {
    for (int f = std::max(a, 0); f <= b && f < static_cast<int>(run.inner_mean.size()); ++f) {
      drift = std::max(drift, std::hypot(run.inner_mean[static_cast<size_t>(f)].x, run.inner_mean[static_cast<size_t>(f)].y));
    }
  }
  int ok = 0;
  for (auto s : run.status) ok += s == TrackingStatus::Ok;
  std::printf("  %d of %d marked markers tracked in >= 95 %% of the frames; largest field value %.2f px; inner grid "
              "drift while untouched %.2f px; %d of %zu frames ok\n",
              steady, n, largest, drift, ok, run.status.size());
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
    const auto frames = real::read_video(v);
    // Two passes: the first finds when the reference is taken, the second keeps the positions a second later.
    const real::Run first = real::run(frames, o, {});
    const int keep_at = std::min(static_cast<int>(frames.size()) - 1, std::max(0, first.reference_frame) + 25);
    const real::Run run = real::run(frames, o, {keep_at});
    const std::string name = std::filesystem::path(v).stem().string();
    if (run.reference_frame < 0) {
      std::printf("%-48s no reference\n", name.c_str());
      recalls.push_back(0);
      continue;
    }
    // The markers OpenCV's blob detector finds a second after the reference was taken, against the tracker's markers
    // there (the reference as it stands then: markers that moved too fast while it was taken are adopted into it).
    const int at = std::min(static_cast<int>(frames.size()) - 1, run.reference_frame + 25);
    const cv::Mat& ref_frame = frames[static_cast<size_t>(at)];
    const auto blobs = real::opencv_blobs(ref_frame);
    std::vector<cv::Point2f> bp;
    for (const auto& k : blobs) bp.push_back(k.pt);
    const auto& pos = run.positions_at.front();
    const auto m = real::match_marks(bp, pos, {}, 4.f);
    const int held = static_cast<int>(std::count_if(m.begin(), m.end(), [](int i) { return i >= 0; }));
    const double recall = blobs.empty() ? 1.0 : static_cast<double>(held) / static_cast<double>(blobs.size());
    recalls.push_back(recall);
    recall_ok += recall >= 0.9;
    save_reference_picture("gelsight_" + name, ref_frame, pos);
    // The inner grid's mean field against Lucas-Kanade's mean flow of the blobs in the same region.
    const auto lk = real::lucas_kanade_mean(frames, run.reference_frame, run.inner);
    std::string axes;
    bool moving = false, all_ok = true;
    for (int a = 0; a < 2; ++a) {
      std::vector<double> ours, theirs;
      for (size_t f = static_cast<size_t>(run.reference_frame); f < frames.size(); ++f) {
        ours.push_back(a ? run.inner_mean[f].y : run.inner_mean[f].x);
        theirs.push_back(a ? lk[f].y : lk[f].x);
      }
      const auto [lo, hi] = std::minmax_element(theirs.begin(), theirs.end());
      const double range = theirs.empty() ? 0.0 : *hi - *lo;
      char b[64];
      if (range > 0.3) {
        const double r = real::pearson(ours, theirs);
        moving = true;
        all_ok = all_ok && r >= 0.9;
        std::snprintf(b, sizeof b, " %s r %.3f (range %.1f px)", a ? "y" : "x", r, range);
      } else {
        std::snprintf(b, sizeof b, " %s still (%.2f px)", a ? "y" : "x", range);
      }
      axes += b;
    }
    motion_videos += moving;
    motion_ok += moving && all_ok;
    std::printf("%-48s %3zu frames, reference %2zu markers, blobs %2zu, held %2d (%.0f %%);%s\n", name.c_str(),
                frames.size(), run.reference.size(), blobs.size(), held, 100.0 * recall, axes.c_str());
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
