// Detect + track + interpolate, frames/s on one core, for 320x240 and 640x480, this library's Pipeline
// against a baseline following the authors' published method:
//   - cv::SimpleBlobDetector on the whole frame with their parameters (dark blobs, area >= 60 px at
//     640x480 (scaled by area for other sizes), circularity >= 0.5, convexity >= 0.8);
//   - reference = first frame's detections; nearest neighbour from the last position accepted under
//     14 px (scaled by width), not one-to-one; a lost marker keeps its last position;
//   - scattered-data interpolation of the displacements at the current marker positions (Delaunay-linear,
//     cv::Subdiv2D) onto the inset grid; cells outside the hull are 0.
// Both run on the same simulated frames (tactile::sim, typical rendering, slip episodes). Accuracy (median
// marker position error, field RMSE against the field of the true markers) is computed outside the timed
// loops and printed beside the speeds, with the speed ratio.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <ctime>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../../../common/tracking/src/kernels.hpp"
#include "../../unit/tracking/sim_eval.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/pipeline.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {

// Thread CPU time: the machine is shared, so wall time would count other processes' work.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Clip {
  std::vector<sim::Episode> episodes;
  int lead_in = 10;
};

const Clip& clip(int width) {
  static std::map<int, Clip> clips;
  auto it = clips.find(width);
  if (it != clips.end()) return it->second;
  sim::SimConfig cfg;
  cfg.sensor = width == 320 ? sim::SensorModel::fv320() : sim::SensorModel::fv640();
  cfg.render.encoding = sim::Encoding::Mono8;
  sim::EpisodeGenerator gen(cfg);
  Clip c;
  c.lead_in = gen.options().lead_in_frames;
  const EventClass classes[] = {EventClass::TranslationalSlip, EventClass::RotationalSlip,
                                EventClass::Rolling,           EventClass::Stable,
                                EventClass::MakingContact,     EventClass::Noncontact};
  uint64_t seed = 700;
  for (EventClass k : classes) c.episodes.push_back(gen.generate(k, ++seed));
  return clips.emplace(width, std::move(c)).first->second;
}

// ---- The authors' method ------------------------------------------------------------------------------
class Baseline {
 public:
  explicit Baseline(cv::Size size) : size_(size), grid_(GridSpec::inset(size)) {
    cv::SimpleBlobDetector::Params p;
    p.filterByColor = true;
    p.blobColor = 0;  // dark blobs
    p.filterByArea = true;
    const double k = static_cast<double>(size.width) / 640.0;
    p.minArea = static_cast<float>(60.0 * k * k);
    p.maxArea = static_cast<float>(5000.0 * k * k);
    p.filterByCircularity = true;
    p.minCircularity = 0.5f;
    p.filterByConvexity = true;
    p.minConvexity = 0.8f;
    p.filterByInertia = false;
    detector_ = cv::SimpleBlobDetector::create(p);
    accept_ = static_cast<float>(14.0 * k);
  }

  void process(const cv::Mat& grey, Field& field) {
    keypoints_.clear();
    detector_->detect(grey, keypoints_);
    if (reference_.empty()) {
      for (const auto& kp : keypoints_) reference_.push_back(kp.pt);
      current_ = reference_;
    } else {
      for (auto& c : current_) {
        float best = accept_;
        cv::Point2f bp = c;
        for (const auto& kp : keypoints_) {
          const float d = std::hypot(kp.pt.x - c.x, kp.pt.y - c.y);
          if (d < best) {
            best = d;
            bp = kp.pt;
          }
        }
        c = bp;  // not one-to-one; a lost marker keeps its last position
      }
    }
    interpolate(field);
  }

  const std::vector<cv::Point2f>& reference() const { return reference_; }
  const std::vector<cv::Point2f>& current() const { return current_; }

 private:
  // Delaunay-linear interpolation at the current positions (Eulerian sample sites, as the authors).
  void interpolate(Field& f) {
    if (f.rows != grid_.rows) f = Field(grid_.rows, grid_.cols);
    f.bounds = grid_.bounds;
    std::fill(f.dx.begin(), f.dx.end(), 0.f);
    std::fill(f.dy.begin(), f.dy.end(), 0.f);
    if (current_.size() < 3) return;
    cv::Subdiv2D sub(cv::Rect(-size_.width, -size_.height, 3 * size_.width, 3 * size_.height));
    std::map<int, size_t> vertex_of;
    for (size_t i = 0; i < current_.size(); ++i) {
      const int v = sub.insert(current_[i]);
      vertex_of[v] = i;
    }
    for (int r = 0; r < grid_.rows; ++r) {
      for (int c = 0; c < grid_.cols; ++c) {
        const cv::Point2f q = grid_.point(r, c);
        int edge = 0, vtx = 0;
        if (sub.locate(q, edge, vtx) == cv::Subdiv2D::PTLOC_ERROR) continue;
        int e = edge;
        int ids[3];
        cv::Point2f pts[3];
        bool ok = true;
        for (int k = 0; k < 3; ++k) {
          const int org = sub.edgeOrg(e, &pts[k]);
          auto it = vertex_of.find(org);
          if (it == vertex_of.end()) {
            ok = false;  // a virtual outer vertex: outside the hull
            break;
          }
          ids[k] = static_cast<int>(it->second);
          e = sub.getEdge(e, cv::Subdiv2D::NEXT_AROUND_LEFT);
        }
        if (!ok) continue;
        const float den = (pts[1].y - pts[2].y) * (pts[0].x - pts[2].x) + (pts[2].x - pts[1].x) * (pts[0].y - pts[2].y);
        if (std::abs(den) < 1e-6f) continue;
        const float w0 = ((pts[1].y - pts[2].y) * (q.x - pts[2].x) + (pts[2].x - pts[1].x) * (q.y - pts[2].y)) / den;
        const float w1 = ((pts[2].y - pts[0].y) * (q.x - pts[2].x) + (pts[0].x - pts[2].x) * (q.y - pts[2].y)) / den;
        const float w2 = 1.f - w0 - w1;
        const float ws[3] = {w0, w1, w2};
        float dx = 0, dy = 0;
        for (int k = 0; k < 3; ++k) {
          const auto i = static_cast<size_t>(ids[k]);
          dx += ws[k] * (current_[i].x - reference_[i].x);
          dy += ws[k] * (current_[i].y - reference_[i].y);
        }
        f.x(r, c) = dx;
        f.y(r, c) = dy;
      }
    }
  }

  cv::Size size_;
  GridSpec grid_;
  cv::Ptr<cv::SimpleBlobDetector> detector_;
  std::vector<cv::KeyPoint> keypoints_;
  std::vector<cv::Point2f> reference_, current_;
  float accept_ = 14.f;
};

struct Summary {
  double fps = 0;
  eval::Score score;
};
std::map<std::string, Summary> g_summary;

eval::Score score_ours(const Clip& c) {
  eval::Score total;
  for (const auto& ep : c.episodes) total.add(eval::run_pipeline(ep, c.lead_in));
  return total;
}

eval::Score score_baseline(const Clip& c) {
  eval::Score total;
  for (const auto& ep : c.episodes) {
    Baseline b(ep.images.front().size());
    Field f;
    std::vector<int> match;
    const float spacing = 35.f * static_cast<float>(ep.images.front().cols) / 640.f;
    for (size_t i = 0; i < ep.images.size(); ++i) {
      b.process(ep.images[i], f);
      if (static_cast<int>(i) < c.lead_in) continue;
      eval::Output o{b.reference(), b.current(), {}, &f, true};
      eval::score_frame(ep.truth[i], o, spacing, match, total);
    }
  }
  return total;
}

void BM_Pipeline(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Clip& c = clip(width);
  // One pipeline per episode, its reference taken before timing; frames after the reference phase,
  // visited forward then backward so the motion stays continuous.
  std::vector<Pipeline> pipes(c.episodes.size());
  FrameResult r;
  for (size_t e = 0; e < c.episodes.size(); ++e) {
    for (int i = 0; i < c.lead_in; ++i) pipes[e].process(c.episodes[e].images[static_cast<size_t>(i)], r);
  }
  std::vector<std::pair<size_t, const cv::Mat*>> frames;
  for (size_t e = 0; e < c.episodes.size(); ++e) {
    const auto& ep = c.episodes[e];
    for (size_t i = static_cast<size_t>(c.lead_in); i < ep.images.size(); ++i) frames.emplace_back(e, &ep.images[i]);
    for (size_t i = ep.images.size(); i-- > static_cast<size_t>(c.lead_in);) frames.emplace_back(e, &ep.images[i]);
  }
  size_t k = 0;
  int64_t n = 0;
  const double t0 = cpu_seconds();
  for (auto _ : state) {
    const auto& [e, img] = frames[k];
    pipes[e].process(*img, r);
    benchmark::DoNotOptimize(r.field.dx.data());
    k = (k + 1) % frames.size();
    ++n;
  }
  const double s = cpu_seconds() - t0;
  state.SetItemsProcessed(n);
  g_summary["ours/" + std::to_string(width)].fps = static_cast<double>(n) / s;
}

void BM_Baseline(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Clip& c = clip(width);
  std::vector<Baseline> bases;
  Field f;
  for (const auto& ep : c.episodes) {
    bases.emplace_back(ep.images.front().size());
    bases.back().process(ep.images.front(), f);
  }
  std::vector<std::pair<size_t, const cv::Mat*>> frames;
  for (size_t e = 0; e < c.episodes.size(); ++e) {
    const auto& ep = c.episodes[e];
    for (size_t i = static_cast<size_t>(c.lead_in); i < ep.images.size(); ++i) frames.emplace_back(e, &ep.images[i]);
  }
  size_t k = 0;
  int64_t n = 0;
  const double t0 = cpu_seconds();
  for (auto _ : state) {
    const auto& [e, img] = frames[k];
    bases[e].process(*img, f);
    benchmark::DoNotOptimize(f.dx.data());
    k = (k + 1) % frames.size();
    ++n;
  }
  const double s = cpu_seconds() - t0;
  state.SetItemsProcessed(n);
  g_summary["baseline/" + std::to_string(width)].fps = static_cast<double>(n) / s;
}

BENCHMARK(BM_Pipeline)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Baseline)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, for both methods
  std::fprintf(stderr, "rendering the simulated clips...\n");
  for (int w : {320, 640}) clip(w);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (int w : {320, 640}) {
    g_summary["ours/" + std::to_string(w)].score = score_ours(clip(w));
    g_summary["baseline/" + std::to_string(w)].score = score_baseline(clip(w));
  }
  std::printf("\nframes/s from the thread's CPU time (one core); disc-fit kernels: %s\n%-9s %-9s %10s %10s %12s %12s %10s %8s\n",
              tracking::detail::isa_name(tracking::detail::best_isa()), "size", "method", "frames/s", "med err px",
              "field RMSE", "tracked %", "swaps", "speedup");
  for (int w : {320, 640}) {
    const auto& o = g_summary["ours/" + std::to_string(w)];
    const auto& b = g_summary["baseline/" + std::to_string(w)];
    const std::string size = w == 320 ? "320x240" : "640x480";
    std::printf("%-9s %-9s %10.0f %10.3f %12.3f %12.2f %10ld %8.2f\n", size.c_str(), "ours", o.fps,
                o.score.median_error(), o.score.field_marker_rmse(), 100 * o.score.tracked_fraction(), o.score.swaps,
                b.fps > 0 ? o.fps / b.fps : 0.0);
    std::printf("%-9s %-9s %10.0f %10.3f %12.3f %12.2f %10ld %8s\n", size.c_str(), "baseline", b.fps,
                b.score.median_error(), b.score.field_marker_rmse(), 100 * b.score.tracked_fraction(), b.score.swaps,
                "1.00");
  }
  std::printf("(field RMSE against the field of the true markers, interpolate_field on the simulator's truth)\n");
  return 0;
}
