// tactile-track: offline marker tracking of a video file (or a camera) into displacement fields.
//   tactile track VIDEO [--csv OUT.csv] [--hsv-video OUT.mp4] [--png-dir DIR] [--view] ...
//   tactile track --make-sim-video OUT.mp4 [--worst] [--size 640x480] [--episodes N]   (a test video)
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/dataset/csv.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/tracking.hpp"

namespace {

using namespace tactile;
using namespace tactile::tracking;

cv::Mat side_by_side(const cv::Mat& frame, const MarkerTracker& t, const Field& field, float max_px) {
  cv::Mat left = frame.clone();
  draw_markers(left, t.positions(), t.tracked(), t.reference(), std::max(2, static_cast<int>(t.marker_radius())));
  HsvOptions ho;
  ho.max_magnitude = max_px;
  ho.size = left.size();
  cv::Mat right = field_to_hsv(field, ho);
  cv::Mat out;
  cv::hconcat(left, right, out);
  return out;
}

int make_sim_video(const std::string& out, bool worst, const std::string& size, int episodes, uint64_t seed) {
  sim::SimConfig cfg;
  cfg.sensor = size == "320x240" ? sim::SensorModel::fv320() : sim::SensorModel::fv640();
  cfg.render = worst ? sim::RenderOptions::worst() : sim::RenderOptions::typical();
  cfg.render.encoding = sim::Encoding::Bgr8;
  sim::EpisodeGenerator gen(cfg);
  cv::VideoWriter w(out, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0,
                    cv::Size(cfg.sensor.width, cfg.sensor.height));
  if (!w.isOpened()) throw IoError("cannot open video writer for '" + out + "'");
  int frames = 0;
  for (int e = 0; e < episodes; ++e) {
    const auto label = static_cast<EventClass>(e % kNumEventClasses);
    const auto ep = gen.generate(label, seed + static_cast<uint64_t>(e));
    // Only the first episode's lead-in is at rest for the tracker's reference; the episodes follow each
    // other as one long recording.
    for (const auto& img : ep.images) {
      w.write(img);
      ++frames;
    }
  }
  std::printf("wrote %s: %d frames (%d episodes, %s, %s rendering)\n", out.c_str(), frames, episodes, size.c_str(),
              worst ? "worst" : "typical");
  return 0;
}

// A frame with its markers drawn (tracked green, filled red, a line from each reference position), twice the size of
// frames narrower than 480 px so that small sensors' markers can be seen.
cv::Mat marked(const cv::Mat& frame, const MarkerTracker& t) {
  cv::Mat bgr;
  if (frame.channels() == 1) {
    cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = frame.clone();
  }
  const float k = bgr.cols < 480 ? 2.f : 1.f;
  if (k != 1.f) cv::resize(bgr, bgr, {}, k, k, cv::INTER_CUBIC);
  if (!t.has_reference()) return bgr;
  std::vector<cv::Point2f> pos, ref;
  for (const auto& p : t.positions()) pos.push_back(p * k);
  for (const auto& p : t.reference()) ref.push_back(p * k);
  draw_markers(bgr, pos, t.tracked(), ref, std::max(2, static_cast<int>(std::lround(k * t.marker_radius()))));
  return bgr;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile-track", [&] {
    CLI::App app{"Offline marker tracking of a tactile sensor's video into 30x30 displacement fields (docs/tracking.md)."};
    std::string video, csv, hsv_video, png_dir, make_video, profile, marked_dir, size = "640x480";
    bool view = false, quiet = false, worst = false;
    int reference_frames = ReferenceOptions{}.frames, episodes = 14, max_frames = 0, marked_every = 100;
    float max_px = 0.f;
    uint64_t seed = 1;
    app.add_option("video", video, "Video file (.mp4/.m4v/.avi) or camera index (0, 1, ...)");
    app.add_option("--profile", profile,
                   "Sensor profile (YAML path or name, see tactile calibrate); default: measured on the first frames");
    app.add_option("--csv", csv, "Write the fields in the authors' CSV layout (one column per frame)");
    app.add_option("--hsv-video", hsv_video, "Write the HSV field (beside the marked frame) as a video");
    app.add_option("--png-dir", png_dir, "Write the HSV field of every frame as PNG into this folder");
    app.add_option("--marked-dir", marked_dir,
                   "Write frames with the markers drawn (tracked green, filled red) as PNG into this folder: the "
                   "reference frame and every --marked-every frames");
    app.add_option("--marked-every", marked_every, "Frames between two marked pictures")->capture_default_str()
        ->check(CLI::PositiveNumber);
    app.add_flag("--view", view, "Show a live window: frame with markers and the HSV field (r: re-reference, q: quit)");
    app.add_option("--max-px", max_px, "Displacement shown at full brightness (px); 0: per frame, like the authors")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--reference-frames", reference_frames, "Frames the reference is taken over")->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--max-frames", max_frames, "Stop after this many frames (0: all)")->check(CLI::NonNegativeNumber);
    app.add_flag("-q,--quiet", quiet, "No per-frame lines");
    app.add_option("--make-sim-video", make_video, "Instead of tracking: write a simulated test video")
        ->group("Test video");
    app.add_flag("--worst", worst, "Simulated video with the simulator's worst conditions")->group("Test video");
    app.add_option("--size", size, "Simulated video size")
        ->check(CLI::IsMember({"640x480", "320x240"}))
        ->group("Test video");
    app.add_option("--episodes", episodes, "Simulated episodes (one per class in turn)")
        ->check(CLI::Range(1, 10000))
        ->group("Test video");
    app.add_option("--seed", seed, "Seed of the simulated video")->group("Test video");
    cli::parse(app, argc, argv);

    if (!make_video.empty()) return make_sim_video(make_video, worst, size, episodes, seed);
    if (video.empty()) throw InvalidInput("a VIDEO is required (or --make-sim-video OUT)");
    cv::VideoCapture cap;
    if (video.find_first_not_of("0123456789") == std::string::npos) {
      cap.open(std::stoi(video));
    } else {
      if (!std::filesystem::exists(video)) throw IoError("video file '" + video + "' does not exist");
      cap.open(video);
    }
    if (!cap.isOpened()) throw IoError("cannot open video '" + video + "'");
    if (!png_dir.empty()) std::filesystem::create_directories(png_dir);
    if (!marked_dir.empty()) std::filesystem::create_directories(marked_dir);

    PipelineOptions po;
    po.tracker.reference.frames = reference_frames;
    if (!profile.empty()) po.profile = load_profile(profile);
    Pipeline pipeline(po);
    std::vector<Field> fields;
    cv::VideoWriter hsv_writer;
    cv::Mat frame;
    FrameResult r;
    int n = 0, measured = 0;
    int by_status[6] = {};
    long tracked_sum = 0, expected_sum = 0;
    int min_tracked = 1 << 30;
    float largest = 0.f;
    uint64_t reference_seen = 0;
    const double fps = cap.get(cv::CAP_PROP_FPS) > 0 ? cap.get(cv::CAP_PROP_FPS) : 30.0;
    const auto write_marked = [&](const std::string& name) {
      const std::string path = marked_dir + "/" + name;
      if (!cv::imwrite(path, marked(frame, pipeline.tracker()))) throw IoError("cannot write " + path);
    };
    while (cap.read(frame)) {
      if (max_frames > 0 && n >= max_frames) break;
      pipeline.process(frame, r);
      fields.push_back(r.field);
      const auto& st = r.stats;
      ++by_status[static_cast<int>(st.status)];
      const auto& trk = pipeline.tracker();
      if (trk.reference_version() != reference_seen && trk.has_reference()) {
        reference_seen = trk.reference_version();
        std::printf("frame %d: reference %s; %s\n", n, st.reference.summary().c_str(),
                    trk.model() ? describe(*trk.model()).c_str() : "");
        if (!marked_dir.empty()) {
          char name[64];
          std::snprintf(name, sizeof name, "reference_%06d.png", n);
          write_marked(name);
        }
      }
      if (!quiet) {
        std::printf("frame %d %s tracked %d filled %d outliers %d expected %d%s%s\n", n,
                    std::string(status_name(st.status)).c_str(), st.tracked, st.filled, st.outliers, st.expected,
                    st.message.empty() ? "" : " ", st.message.c_str());
      }
      if (st.status == TrackingStatus::Ok || st.status == TrackingStatus::Covered) {
        ++measured;
        tracked_sum += st.tracked;
        expected_sum += st.expected;
        min_tracked = std::min(min_tracked, st.tracked);
        for (size_t g = 0; g < r.field.size(); ++g) {
          largest = std::max(largest, std::hypot(r.field.dx[g], r.field.dy[g]));
        }
      }
      if (!marked_dir.empty() && n % marked_every == 0) {
        char name[64];
        std::snprintf(name, sizeof name, "frame_%06d.png", n);
        write_marked(name);
      }
      if (!hsv_video.empty() || view || !png_dir.empty()) {
        cv::Mat bgr = frame.channels() == 1 ? cv::Mat() : frame;
        if (frame.channels() == 1) cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
        if (!png_dir.empty()) {
          HsvOptions ho;
          ho.max_magnitude = max_px;
          char name[64];
          std::snprintf(name, sizeof name, "/hsv_%06d.png", n);
          if (!cv::imwrite(png_dir + name, field_to_hsv(r.field, ho))) throw IoError("cannot write " + png_dir + name);
        }
        if (!hsv_video.empty() || view) {
          const cv::Mat both = side_by_side(bgr, pipeline.tracker(), r.field, max_px);
          if (!hsv_video.empty()) {
            if (!hsv_writer.isOpened()) {
              hsv_writer.open(hsv_video, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, both.size());
              if (!hsv_writer.isOpened()) throw IoError("cannot open video writer for '" + hsv_video + "'");
            }
            hsv_writer.write(both);
          }
          if (view) {
            cv::imshow("tactile-track", both);
            const int key = cv::waitKey(1) & 0xff;
            if (key == 'q' || key == 27) break;
            if (key == 'r') pipeline.request_reference();
          }
        }
      }
      ++n;
    }
    if (n == 0) throw IoError("video '" + video + "' holds no frames");
    if (!csv.empty()) dataset::write_authors_csv(csv, fields);
    const auto& last = pipeline.tracker().last_stats();
    std::printf("%d frames: %d measured, no_reference %d, covered %d, jump %d, implausible %d, bad %d\n", n, measured,
                by_status[0], by_status[2], by_status[3], by_status[5], by_status[4]);
    std::printf("reference %s; tracked mean %.1f min %d of %d; largest field value %.1f px%s%s\n",
                last.reference.summary().c_str(), measured ? static_cast<double>(tracked_sum) / measured : 0.0,
                measured ? min_tracked : 0, last.expected, largest, csv.empty() ? "" : "; fields written to ",
                csv.c_str());
    return 0;
  });
}
