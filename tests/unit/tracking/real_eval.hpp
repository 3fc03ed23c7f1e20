#pragma once
// Tracking scored on real footage (../shared/data/real, see its README): the FingerVision clip against the hand-marked
// marker positions of tests/fixtures/real/, and GelSight Mini videos against independent references: OpenCV's blob
// detector (how many markers a frame holds) and OpenCV's pyramidal Lucas-Kanade optical flow (how the markers move).
// Shared by the tests (test_real_footage.cpp) and the benchmark (bin/real_tracking).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "tactile/core/error.hpp"
#include "tactile/tracking/pipeline.hpp"

namespace tactile::tracking::real {

/// Where the real footage is: $TACTILE_REAL_DATA, else shared/data/real beside the source tree or beside one of its
/// parent folders (a clone anywhere under the folder that holds `shared/`), else /work/shared/data/real (the
/// project's machine); empty if none exists.
inline std::string data_dir() {
  if (const char* e = std::getenv("TACTILE_REAL_DATA")) return e;
  for (const char* base : {static_cast<const char*>(std::getenv("TACTILE_SOURCE_DIR")), TACTILE_SOURCE_DIR_DEFAULT}) {
    if (!base) continue;
    std::error_code ec;
    for (auto dir = std::filesystem::weakly_canonical(base, ec); !dir.empty(); dir = dir.parent_path()) {
      const auto p = dir / "shared" / "data" / "real";
      if (std::filesystem::is_directory(p, ec)) return p.string();
      if (dir == dir.parent_path()) break;
    }
  }
  if (std::filesystem::is_directory("/work/shared/data/real")) return "/work/shared/data/real";
  return {};
}

/// How a clip is altered before tracking: as recorded, upscaled to twice its size, mirrored left-right.
enum class Transform { None, Upscale, Mirror };
inline const char* transform_name(Transform t) {
  return t == Transform::Upscale ? "upscaled x2" : t == Transform::Mirror ? "mirrored" : "as recorded";
}
inline cv::Mat apply(const cv::Mat& f, Transform t) {
  cv::Mat out;
  if (t == Transform::Upscale) {
    cv::resize(f, out, {}, 2.0, 2.0, cv::INTER_LINEAR);
  } else if (t == Transform::Mirror) {
    cv::flip(f, out, 1);
  } else {
    out = f;
  }
  return out;
}
inline cv::Point2f apply(cv::Point2f p, Transform t, cv::Size original) {
  if (t == Transform::Upscale) return {2.f * p.x + 0.5f, 2.f * p.y + 0.5f};  // pixel centres: (x + 0.5) 2 - 0.5
  if (t == Transform::Mirror) return {static_cast<float>(original.width - 1) - p.x, p.y};
  return p;
}

/// Every frame of a video (BGR as decoded), at most `limit` (0: all). Throws IoError if it cannot be read.
inline std::vector<cv::Mat> read_video(const std::string& path, size_t limit = 0) {
  cv::VideoCapture cap(path);
  if (!cap.isOpened()) throw IoError("cannot open video " + path);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while ((limit == 0 || frames.size() < limit) && cap.read(f) && !f.empty()) frames.push_back(f.clone());
  if (frames.empty()) throw IoError("video " + path + " holds no frames");
  return frames;
}

/// The hand-marked frames of a fixture file.
struct MarkedFrame {
  int index = 0;
  std::vector<cv::Point2f> markers;
};
inline std::vector<MarkedFrame> read_fixture(const std::string& path) {
  const YAML::Node root = YAML::LoadFile(path);
  std::vector<MarkedFrame> out;
  for (const auto& f : root["frames"]) {
    MarkedFrame m;
    m.index = f["index"].as<int>();
    for (const auto& p : f["markers"]) m.markers.emplace_back(p[0].as<float>(), p[1].as<float>());
    out.push_back(std::move(m));
  }
  return out;
}

/// One pass of a pipeline over a clip: per frame the status, the field's largest value and the inner grid's mean
/// field; per reference marker whether it was tracked in each frame; the positions at chosen frames.
struct Run {
  std::vector<TrackingStatus> status;
  std::vector<float> largest;
  std::vector<cv::Point2f> inner_mean;  // mean (dx, dy) of the cells of the inner half of the grid
  cv::Rect2f inner;                     // those cells' extent in the image, px
  std::vector<std::vector<uint8_t>> tracked;  // [frame][marker] (empty rows before the reference)
  std::vector<cv::Point2f> reference;         // the reference markers (as of the last frame; adopted ones appended)
  std::vector<cv::Point2f> first_positions;   // the markers' positions in the first frame with a reference
  int reference_frame = -1;                    // the first frame with a reference
  ReferenceQuality quality;
  float spacing = 0.f;                         // the marker model's spacing, px
  std::vector<std::vector<cv::Point2f>> positions_at;  // [frame] the markers' positions (every frame)
  std::vector<std::vector<uint8_t>> tracked_at;         // [frame] whether each was tracked (every frame)
};

inline Run run(const std::vector<cv::Mat>& frames, const PipelineOptions& options) {
  Pipeline p(options);
  Run out;
  FrameResult r;
  for (size_t f = 0; f < frames.size(); ++f) {
    p.process(frames[f], r);
    const auto& t = p.tracker();
    out.status.push_back(r.stats.status);
    const bool measured = t.has_reference() && r.stats.status != TrackingStatus::NoReference &&
                          r.stats.status != TrackingStatus::BadInput;
    if (measured && out.reference_frame < 0) {
      out.reference_frame = static_cast<int>(f);
      out.quality = r.stats.reference;
      out.first_positions.assign(t.positions().begin(), t.positions().end());
    }
    float big = 0.f;
    cv::Point2f mean(0, 0);
    int cells = 0;
    for (int rr = 0; rr < r.field.rows; ++rr) {
      for (int c = 0; c < r.field.cols; ++c) {
        big = std::max(big, std::hypot(r.field.x(rr, c), r.field.y(rr, c)));
        if (rr >= r.field.rows / 4 && rr < 3 * r.field.rows / 4 && c >= r.field.cols / 4 && c < 3 * r.field.cols / 4) {
          mean += cv::Point2f(r.field.x(rr, c), r.field.y(rr, c));
          ++cells;
        }
      }
    }
    if (measured && out.inner.area() == 0) {
      const GridSpec g = GridSpec::from_bounds(r.field.bounds, r.field.rows, r.field.cols);
      const cv::Point2f a = g.point(r.field.rows / 4, r.field.cols / 4);
      const cv::Point2f b = g.point(3 * r.field.rows / 4 - 1, 3 * r.field.cols / 4 - 1);
      out.inner = cv::Rect2f(a, b);
    }
    out.largest.push_back(measured ? big : 0.f);
    out.inner_mean.push_back(measured && cells ? mean * (1.f / static_cast<float>(cells)) : cv::Point2f(0, 0));
    out.tracked.emplace_back(measured ? std::vector<uint8_t>(t.tracked().begin(), t.tracked().end())
                                      : std::vector<uint8_t>{});
    out.positions_at.emplace_back(t.positions().begin(), t.positions().end());
    out.tracked_at.emplace_back(t.tracked().begin(), t.tracked().end());
  }
  out.reference.assign(p.tracker().reference().begin(), p.tracker().reference().end());
  if (const auto& m = p.tracker().model()) out.spacing = m->spacing;
  return out;
}

/// For each mark, the reference marker whose tracked position in that frame lies within tol px (-1: none).
inline std::vector<int> match_marks(const std::vector<cv::Point2f>& marks, const std::vector<cv::Point2f>& positions,
                                    const std::vector<uint8_t>& tracked, float tol) {
  std::vector<int> m(marks.size(), -1);
  for (size_t k = 0; k < marks.size(); ++k) {
    float best = tol;
    for (size_t i = 0; i < positions.size(); ++i) {
      if (i < tracked.size() && !tracked[i]) continue;
      const float d = std::hypot(positions[i].x - marks[k].x, positions[i].y - marks[k].y);
      if (d < best) best = d, m[k] = static_cast<int>(i);
    }
  }
  return m;
}

/// OpenCV's blob detector, set for dark round blobs of 1.6..15 px radius at 320x240 (scaled with the width): the
/// independent count of markers in a frame.
inline std::vector<cv::KeyPoint> opencv_blobs(const cv::Mat& frame) {
  cv::Mat grey;
  if (frame.channels() == 3) {
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = frame;
  }
  const double k = grey.cols / 320.0;
  cv::SimpleBlobDetector::Params p;
  p.filterByColor = true;
  p.blobColor = 0;
  p.minThreshold = 10;
  p.maxThreshold = 220;
  p.thresholdStep = 10;
  p.filterByArea = true;
  p.minArea = static_cast<float>(8.0 * k * k);
  p.maxArea = static_cast<float>(700.0 * k * k);
  p.filterByCircularity = true;
  p.minCircularity = 0.7f;
  p.filterByConvexity = true;
  p.minConvexity = 0.85f;
  p.filterByInertia = true;
  p.minInertiaRatio = 0.5f;
  p.minDistBetweenBlobs = static_cast<float>(4.0 * k);
  std::vector<cv::KeyPoint> kp;
  cv::SimpleBlobDetector::create(p)->detect(grey, kp);
  return kp;
}

/// Pearson's correlation of two series (0 when either is constant).
inline double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 3) return 0.0;
  const double ma = std::accumulate(a.begin(), a.begin() + static_cast<long>(n), 0.0) / static_cast<double>(n);
  const double mb = std::accumulate(b.begin(), b.begin() + static_cast<long>(n), 0.0) / static_cast<double>(n);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

/// A region's mean marker motion by pyramidal Lucas-Kanade from frame `from` on: the blobs OpenCV's detector finds in
/// that frame inside `region`, followed frame to frame; per frame the mean displacement of those still followed (0
/// before `from`).
inline std::vector<cv::Point2f> lucas_kanade_mean(const std::vector<cv::Mat>& frames, int from, cv::Rect2f region) {
  std::vector<cv::Point2f> out(frames.size(), cv::Point2f(0, 0));
  if (from < 0 || static_cast<size_t>(from) >= frames.size()) return out;
  const auto grey = [](const cv::Mat& f) {
    cv::Mat g;
    if (f.channels() == 3) {
      cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
    } else {
      g = f;
    }
    return g;
  };
  cv::Mat prev = grey(frames[static_cast<size_t>(from)]);
  std::vector<cv::Point2f> start, pts;
  for (const auto& k : opencv_blobs(frames[static_cast<size_t>(from)])) {
    if (region.contains(k.pt)) start.push_back(k.pt);
  }
  pts = start;
  std::vector<uint8_t> alive(start.size(), 1);
  const int win = 2 * static_cast<int>(std::lround(10.0 * prev.cols / 320.0)) + 1;
  for (size_t f = static_cast<size_t>(from) + 1; f < frames.size() && !pts.empty(); ++f) {
    const cv::Mat cur = grey(frames[f]);
    std::vector<cv::Point2f> next;
    std::vector<uint8_t> st;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev, cur, pts, next, st, err, cv::Size(win, win), 3);
    cv::Point2f sum(0, 0);
    int n = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      alive[i] = alive[i] && st[i];
      if (!alive[i]) continue;
      sum += next[i] - start[i];
      ++n;
    }
    out[f] = n ? sum * (1.f / static_cast<float>(n)) : out[f - 1];
    pts = next;
    prev = cur;
  }
  return out;
}

/// The FingerVision clip scored against its hand-marked frames (the figures).
struct FingerVisionScore {
  int reference_frame = -1;
  ReferenceQuality quality;
  struct Marked {
    int index = 0;
    size_t marked = 0;
    int in_reference = 0, tracked = 0;
  };
  std::vector<Marked> marked;  // per marked frame after the reference
  int held = 0;                // marked markers of the first marked frame after the reference that it holds
  int steady = 0;              // ... of them tracked in >= 95 % of the frames
  float largest = 0.f;         // the largest field value over the clip, px
  float drift = 0.f;           // the largest inner-grid mean field while nothing touches the gel, px
  int ok_frames = 0, frames = 0;
  std::vector<cv::Point2f> reference;
};

/// `frames` (already transformed by `tf`) against the marks (in the recorded clip's coordinates, `original` its size);
/// `untouched` the frame ranges where nothing touches the gel (drift).
inline FingerVisionScore score_fingervision(const std::vector<cv::Mat>& frames, const std::vector<MarkedFrame>& marks,
                                            Transform tf, cv::Size original, const PipelineOptions& options,
                                            const std::vector<std::pair<int, int>>& untouched) {
  const Run r = run(frames, options);
  FingerVisionScore out;
  out.reference_frame = r.reference_frame;
  out.quality = r.quality;
  out.reference = r.reference;
  const float tol = 2.f * (tf == Transform::Upscale ? 2.f : 1.f);
  std::vector<int> held;
  bool first = true;
  for (size_t k = 0; k < marks.size(); ++k) {
    if (r.reference_frame < 0 || marks[k].index <= r.reference_frame) continue;
    std::vector<cv::Point2f> m;
    for (const auto& p : marks[k].markers) m.push_back(apply(p, tf, original));
    const auto by_ref = match_marks(m, r.reference, {}, tol);
    const auto idx = static_cast<size_t>(marks[k].index);
    const auto by_track = match_marks(m, r.positions_at[idx], r.tracked_at[idx], tol);
    const auto count = [](const std::vector<int>& v) {
      return static_cast<int>(std::count_if(v.begin(), v.end(), [](int i) { return i >= 0; }));
    };
    out.marked.push_back({marks[k].index, m.size(), count(by_ref), count(by_track)});
    if (first) held = by_ref, first = false;
  }
  for (int i : held) {
    if (i < 0) continue;
    ++out.held;
    int frames_with = 0, tracked = 0;
    for (const auto& row : r.tracked) {
      if (row.size() <= static_cast<size_t>(i)) continue;
      ++frames_with;
      tracked += row[static_cast<size_t>(i)];
    }
    out.steady += frames_with && tracked >= 0.95 * frames_with;
  }
  for (float v : r.largest) out.largest = std::max(out.largest, v);
  for (const auto& [a, b] : untouched) {
    for (int f = std::max({a, r.reference_frame, 0}); f <= b && f < static_cast<int>(r.inner_mean.size()); ++f) {
      const auto& m = r.inner_mean[static_cast<size_t>(f)];
      out.drift = std::max(out.drift, std::hypot(m.x, m.y));
    }
  }
  for (auto st : r.status) out.ok_frames += st == TrackingStatus::Ok;
  out.frames = static_cast<int>(r.status.size());
  return out;
}

/// One GelSight Mini video scored against OpenCV: the markers its blob detector finds a second after the reference was
/// taken against the tracker's markers there (the reference as it stands then: markers that moved too fast while it
/// was taken are adopted into it); the inner grid's mean field against Lucas-Kanade's mean flow of the blobs there.
struct GelSightScore {
  int reference_frame = -1;  // -1: no reference at all
  size_t frames = 0, reference_markers = 0, blobs = 0;
  int held = 0;
  double recall = 0.0;
  int moving_axes = 0, following_axes = 0;  // axes whose LK motion spans > 0.3 px; of them with r >= 0.9
  double r[2] = {0, 0}, range[2] = {0, 0};
  float largest = 0.f;  // the largest field value over the video, px
  float spacing = 0.f;  // the marker model's spacing, px
  cv::Mat frame;                      // the frame compared
  std::vector<cv::Point2f> positions;  // the tracker's markers there
  bool moving() const { return moving_axes > 0; }
  bool follows() const { return moving_axes > 0 && following_axes == moving_axes; }
};

inline GelSightScore score_gelsight(const std::vector<cv::Mat>& frames, const PipelineOptions& options) {
  GelSightScore out;
  out.frames = frames.size();
  const Run r = run(frames, options);
  out.reference_frame = r.reference_frame;
  if (r.reference_frame < 0) return out;
  out.reference_markers = r.reference.size();
  for (float v : r.largest) out.largest = std::max(out.largest, v);
  out.spacing = r.spacing;
  // A second after the reference was taken.
  const int at = std::min(static_cast<int>(frames.size()) - 1, r.reference_frame + 25);
  out.frame = frames[static_cast<size_t>(at)];
  out.positions = r.positions_at[static_cast<size_t>(at)];
  const auto blobs = opencv_blobs(out.frame);
  out.blobs = blobs.size();
  std::vector<cv::Point2f> bp;
  for (const auto& k : blobs) bp.push_back(k.pt);
  const auto m = match_marks(bp, out.positions, {}, 4.f);
  out.held = static_cast<int>(std::count_if(m.begin(), m.end(), [](int i) { return i >= 0; }));
  out.recall = blobs.empty() ? 1.0 : static_cast<double>(out.held) / static_cast<double>(blobs.size());
  const auto lk = lucas_kanade_mean(frames, r.reference_frame, r.inner);
  for (int a = 0; a < 2; ++a) {
    std::vector<double> ours, theirs;
    for (size_t f = static_cast<size_t>(r.reference_frame); f < frames.size(); ++f) {
      ours.push_back(a ? r.inner_mean[f].y : r.inner_mean[f].x);
      theirs.push_back(a ? lk[f].y : lk[f].x);
    }
    const auto [lo, hi] = std::minmax_element(theirs.begin(), theirs.end());
    out.range[a] = theirs.empty() ? 0.0 : *hi - *lo;
    if (out.range[a] > 0.3) {
      out.r[a] = pearson(ours, theirs);
      ++out.moving_axes;
      out.following_axes += out.r[a] >= 0.9;
    }
  }
  return out;
}

}  // namespace tactile::tracking::real
