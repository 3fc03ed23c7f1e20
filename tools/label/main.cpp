// tactile-label: the paper's data collection. The operator applies a contact event to the sensor and presses
// the key of its class; the tool stores the 1 s window of displacement fields that ended a reaction delay
// before the key press (see docs/sensors.md).
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "labeller.hpp"
#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"
#include "tactile/services/camera_runner.hpp"
#include "tactile/tracking/pipeline.hpp"
#include "tactile/tracking/visualize.hpp"

namespace {

using namespace tactile;
namespace tdds = tactile::dds;

const cv::Scalar kClassColours[kNumEventClasses] = {{60, 60, 230},  {40, 170, 250}, {60, 200, 60}, {200, 160, 60},
                                                    {160, 160, 160}, {200, 80, 200}, {80, 200, 220}};

/// What the window shows; made by the processing thread, drawn by the GUI thread.
struct View {
  cv::Mat image;   // camera frame with markers, BGR
  cv::Mat hsv;     // field picture, BGR
  std::string tracking;
  uint64_t index = 0;
  double stream_s = 0;
  bool fresh = false;
};

struct Shared {
  std::mutex mutex;
  View view;
  std::string status = "waiting for frames";
  int flash_class = -1;
  int64_t flash_until_ns = 0;
  std::atomic<bool> quit{false};
  std::deque<char> keys;  // keys typed in the window, applied by the processing thread at the next frame
};

cv::Mat compose(const View& v, const label::Labeller& lab, const Shared& sh, const std::string& source_name) {
  const int W = 640 + 480, H = 480 + 210;
  cv::Mat canvas(H, W, CV_8UC3, cv::Scalar(28, 28, 28));
  if (!v.image.empty()) {
    cv::Mat img;
    cv::resize(v.image, img, {640, 480}, 0, 0, cv::INTER_LINEAR);
    img.copyTo(canvas(cv::Rect(0, 0, 640, 480)));
  }
  if (!v.hsv.empty()) v.hsv.copyTo(canvas(cv::Rect(640, 0, 480, 480)));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  auto text = [&](const std::string& s, cv::Point p, double scale, cv::Scalar c, int th = 1) {
    cv::putText(canvas, s, p, font, scale, cv::Scalar(0, 0, 0), th + 2, cv::LINE_AA);
    cv::putText(canvas, s, p, font, scale, c, th, cv::LINE_AA);
  };
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s  frame %llu  t %.1f s", source_name.c_str(),
                static_cast<unsigned long long>(v.index), v.stream_s);
  text(buf, {8, 22}, 0.55, {255, 255, 255});
  text(v.tracking, {8, 46}, 0.5, {200, 255, 200});
  text("HSV field (hue = direction, value = magnitude)", {650, 22}, 0.5, {255, 255, 255});
  // Per-class counts against the target.
  const int y0 = 480 + 12, row = 22;
  const int target = lab.options().target_per_class;
  for (int c = 0; c < kNumEventClasses; ++c) {
    const int y = y0 + c * row;
    const int n = lab.count(static_cast<EventClass>(c));
    const cv::Scalar colour = c == sh.flash_class ? cv::Scalar(0, 255, 255) : cv::Scalar(230, 230, 230);
    std::snprintf(buf, sizeof buf, "%d %s", c + 1, std::string(event_name(static_cast<EventClass>(c))).c_str());
    text(buf, {10, y + 15}, 0.5, colour);
    std::snprintf(buf, sizeof buf, "%d / %d", n, target);
    text(buf, {215, y + 15}, 0.5, colour);
    const cv::Rect bar(330, y + 3, 400, 14);
    cv::rectangle(canvas, bar, cv::Scalar(80, 80, 80), cv::FILLED);
    const int filled = target > 0 ? std::min(400, 400 * n / target) : 0;
    cv::rectangle(canvas, cv::Rect(bar.x, bar.y, filled, bar.height), kClassColours[c], cv::FILLED);
    cv::rectangle(canvas, bar, cv::Scalar(150, 150, 150), 1);
  }
  std::snprintf(buf, sizeof buf, "total %d samples", lab.total());
  text(buf, {760, y0 + 15}, 0.5, {230, 230, 230});
  std::snprintf(buf, sizeof buf, "window %d frames, delay %d frames", lab.options().window_frames,
                lab.options().delay_frames);
  text(buf, {760, y0 + 15 + row}, 0.5, {230, 230, 230});
  text("file " + lab.output().filename().string(), {760, y0 + 15 + 2 * row}, 0.5, {180, 180, 180});
  text(sh.status, {10, H - 30}, 0.55, {0, 255, 255});
  text("keys: 1-7 label   u undo   r new reference   s save   p screenshot   q/Esc quit", {10, H - 8}, 0.5,
       {170, 170, 170});
  if (sh.flash_class >= 0 && monotonic_ns() < sh.flash_until_ns) {
    cv::rectangle(canvas, cv::Rect(0, 0, W, 480), kClassColours[sh.flash_class], 6);
  }
  return canvas;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile-label", [&] {
    CLI::App app{
        "Labelled data collection, the paper's way: the window shows the live camera image and its HSV\n"
        "displacement field; apply a contact event to the sensor by hand, then press its class key:\n"
        "  1 translational_slip  2 rotational_slip  3 rolling  4 stable  5 noncontact  6 making_contact\n"
        "  7 breaking_contact    u undo the last sample   r take a new tracking reference (gel at rest!)\n"
        "  s save now   p screenshot   q or Esc quit (saves)\n"
        "Each key stores the window of --window frames (1 s at 30 Hz) that ended --delay-ms before the key\n"
        "press (the operator's reaction time; paper: 100 ms = 3 frames) into a tactile::dataset file.\n"
        "Frames come from tactile/<sensor>/image_raw (a running tactile camera) or, with --source, straight\n"
        "from a local source (same syntax as tactile camera: sim, v4l2:/dev/video0, video:FILE, images:DIR).\n"
        "--keys drives it without a person (tests under xvfb-run). See docs/sensors.md."};
    std::string sensor = "left", source_text, output, keys_text, screenshot, log_path, object, split_name = "train",
                log_level;
    double delay_ms = 100, rate = 30, duration = 0, hsv_max = 2.0, max_gap_ms = 250;
    int delay_override = -1, window = 30, target = 500, undo_depth = 10, domain = -1;
    bool resume = false, headless = false;
    app.add_option("-o,--output", output, "dataset file to write (tactile::dataset format)")->required();
    app.add_option("--sensor", sensor, "sensor name: frames from tactile/<sensor>/image_raw")->capture_default_str();
    app.add_option("--source", source_text, "read frames from a local source instead of DDS (e.g. sim:rolling)");
    app.add_option("--delay-ms", delay_ms, "operator reaction delay the window is shifted back by, ms")
        ->check(CLI::Range(0.0, 5000.0))
        ->capture_default_str();
    app.add_option("--delay-frames", delay_override, "the delay in frames (overrides --delay-ms)")->check(CLI::Range(0, 300));
    app.add_option("--rate", rate, "frame rate of the stream, Hz (delay conversion, sample rate)")
        ->check(CLI::Range(1.0, 1000.0))
        ->capture_default_str();
    app.add_option("--window", window, "frames per labelled window")->check(CLI::Range(1, 600))->capture_default_str();
    app.add_option("--target", target, "samples wanted per class (shown as bars)")->check(CLI::Range(1, 1000000))
        ->capture_default_str();
    app.add_option("--undo-depth", undo_depth, "samples that can be undone (kept back from the file until then)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    app.add_option("--max-gap-ms", max_gap_ms,
                   "refuse a window in which two frames are further apart than this (frames were lost)")
        ->check(CLI::Range(1.0, 1e6))
        ->capture_default_str();
    app.add_option("--object", object, "name of the object being used (stored with each sample)");
    app.add_option("--split", split_name, "split stored with the samples: train, validation or held_out")
        ->capture_default_str();
    app.add_flag("--resume", resume, "keep the samples already in --output and add to them");
    app.add_option("--keys", keys_text,
                   "scripted key presses KEY@SECONDS,... in stream time (seconds since the first frame's stamp), e.g. "
                   "\"1@2.0,u@3.0,4@3.5,q@5\"");
    app.add_option("--duration", duration, "quit after this many seconds of stream time (0: never)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--screenshot", screenshot, "write the window's picture to this PNG on quit (and on key p)");
    app.add_option("--log", log_path, "CSV log of every key action (label/undo, frames, stamps)");
    app.add_option("--hsv-max", hsv_max, "displacement (px) shown at full brightness; 0: normalise each field")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_flag("--headless", headless, "no window (scripted runs without a display)");
    app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
    cli::add_domain_option(app, domain);
    tactile::cli::parse(app, argc, argv);
    log::init("label", log_level);
    install_shutdown_handlers();

    const auto split = dataset::split_from_name(split_name);
    if (!split) throw InvalidInput("--split '" + split_name + "' is not train, validation or held_out");
    auto script = label::parse_keys(keys_text);
    label::LabelOptions lo;
    lo.window_frames = window;
    lo.delay_frames = delay_override >= 0 ? delay_override : label::delay_frames(delay_ms, rate);
    lo.target_per_class = target;
    lo.undo_depth = undo_depth;
    lo.rate_hz = static_cast<float>(rate);
    lo.object = object;
    lo.split = *split;
    lo.max_gap_ns = static_cast<int64_t>(max_gap_ms * 1e6);
    const std::string source_name = source_text.empty() ? tdds::sensor_topic(sensor, "image_raw") : source_text;
    dataset::Metadata meta{{"generator", "tactile label"},
                           {"source", "labelled by hand"},
                           {"sensor", source_name},
                           {"delay_frames", std::to_string(lo.delay_frames)},
                           {"delay_ms", std::to_string(lo.delay_frames * 1000.0 / rate)},
                           {"window_frames", std::to_string(window)},
                           {"rate_hz", std::to_string(rate)}};
    label::Labeller lab(output, lo, resume, meta);
    label::ActionLog action_log(log_path);
    Shared sh;

    tracking::Pipeline pipeline;
    tracking::HsvOptions hsv_opts;
    hsv_opts.max_magnitude = static_cast<float>(hsv_max);
    hsv_opts.size = {480, 480};
    std::optional<int64_t> t0_ns;
    size_t next_key = 0;
    uint64_t last_reference = 0;
    std::mutex lab_mutex;  // the Labeller is used by the processing thread and, on quit, by main
    std::string pending_shot;

    auto take_screenshot = [&](const std::string& path) {  // called with lab_mutex held
      if (path.empty()) return;
      cv::Mat canvas;
      {
        std::lock_guard<std::mutex> lock(sh.mutex);
        canvas = compose(sh.view, lab, sh, source_name);
      }
      if (!cv::imwrite(path, canvas)) spdlog::error("cannot write the screenshot '{}'", path);
      else spdlog::info("screenshot {}", path);
    };

    auto apply_key = [&](char k) {
      std::string status;
      int flash = -1;
      if (k >= '1' && k <= '7') {
        const auto c = static_cast<EventClass>(k - '1');
        const auto a = lab.label(c);
        action_log.write("label", a);
        status = a.message;
        if (a.ok) flash = k - '1';
      } else if (k == 'u') {
        const auto a = lab.undo();
        action_log.write("undo", a);
        status = a.message;
      } else if (k == 'r') {
        pipeline.request_reference();
        lab.clear_frames();
        status = "taking a new tracking reference: keep the gel at rest";
      } else if (k == 's') {
        status = "samples are written once they can no longer be undone; the file is complete on quit";
      } else if (k == 'p') {
        pending_shot = screenshot.empty() ? output + ".png" : screenshot;
      } else if (k == 'q' || k == 27) {
        sh.quit = true;
        status = "quitting";
      }
      std::lock_guard<std::mutex> lock(sh.mutex);
      if (!status.empty()) sh.status = status;
      if (flash >= 0) {
        sh.flash_class = flash;
        sh.flash_until_ns = monotonic_ns() + 600'000'000;
      }
      if (!status.empty()) spdlog::info("{}", status);
    };

    // Processing, on the thread that delivers frames (one at a time): track, store, apply keys, make the view.
    auto on_frame = [&](const cv::Mat& image, Stamp stamp, uint64_t index) {
      if (sh.quit) return;
      std::lock_guard<std::mutex> lock(lab_mutex);
      if (!t0_ns) t0_ns = to_nanoseconds(stamp);
      const double t = static_cast<double>(to_nanoseconds(stamp) - *t0_ns) * 1e-9;
      auto r = pipeline.process(image);
      const auto status = r.stats.status;
      const bool valid = status == tracking::TrackingStatus::Ok || status == tracking::TrackingStatus::Jump ||
                         status == tracking::TrackingStatus::Covered;
      if (pipeline.tracker().reference_version() != last_reference) {
        last_reference = pipeline.tracker().reference_version();
        lab.clear_frames();
      }
      lab.push({r.field, stamp, index, valid});
      while (next_key < script.size() && script[next_key].t <= t) apply_key(script[next_key++].key);
      std::deque<char> typed;
      {
        std::lock_guard<std::mutex> l2(sh.mutex);
        typed.swap(sh.keys);
      }
      for (char k : typed) apply_key(k);
      if (duration > 0 && t >= duration) sh.quit = true;

      View v;
      if (image.channels() == 1) cv::cvtColor(image, v.image, cv::COLOR_GRAY2BGR);
      else v.image = image.clone();
      const auto& tr = pipeline.tracker();
      if (tr.has_reference()) tracking::draw_markers(v.image, tr.positions(), tr.tracked(), tr.reference(), 3);
      v.hsv = tracking::field_to_hsv(r.field, hsv_opts);
      char buf[160];
      std::snprintf(buf, sizeof buf, "tracking %s  markers %d/%d", std::string(tracking::status_name(status)).c_str(),
                    r.stats.tracked, r.stats.expected);
      v.tracking = buf;
      v.index = index;
      v.stream_s = t;
      v.fresh = true;
      {
        std::lock_guard<std::mutex> l2(sh.mutex);
        sh.view = std::move(v);
      }
      if (!pending_shot.empty()) {
        take_screenshot(pending_shot);
        pending_shot.clear();
      }
    };

    // Frame delivery: DDS subscription or a local source on its own paced thread.
    std::unique_ptr<tdds::Participant> participant;
    std::unique_ptr<tdds::Subscriber<sensor_msgs::msg::Image>> sub;
    std::unique_ptr<camera::SourceRunner> runner;
    uint64_t received = 0;
    if (source_text.empty()) {
      tdds::check_sensor_name(sensor);
      tdds::ParticipantOptions po;
      po.name = "label";
      if (domain >= 0) po.domain = domain;
      participant = std::make_unique<tdds::Participant>(po);
      sub = std::make_unique<tdds::Subscriber<sensor_msgs::msg::Image>>(
          *participant, tdds::sensor_topic(sensor, "image_raw"), tdds::qos(tdds::QosPreset::Sensor),
          [&](const sensor_msgs::msg::Image& m, const tdds::ReceiveInfo&) {
            on_frame(tdds::view_image(m), tdds::from_msg(m.header().stamp()), received++);
          });
      spdlog::info("labelling {} into {} (delay {} frames)", source_name, output, lo.delay_frames);
    } else {
      camera::SourceDefaults d;
      d.fps = rate;
      auto src = camera::open_source(camera::parse_source(source_text, "--source"), d);
      runner = std::make_unique<camera::SourceRunner>(std::move(src), camera::RunnerOptions{},
                                                      [&](camera::CapturedFrame& f) {
                                                        on_frame(f.image, f.stamp, f.index);
                                                        return !sh.quit.load();
                                                      });
      runner->start();
      spdlog::info("labelling {} into {} (delay {} frames)", runner->source().describe(), output, lo.delay_frames);
    }

    const std::string title = "tactile label";
    if (!headless) cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
    while (!sh.quit && !shutdown_requested()) {
      if (runner && runner->finished()) {
        std::lock_guard<std::mutex> lock(sh.mutex);
        sh.status = "the source ended";
        sh.quit = true;
        break;
      }
      if (headless) {
        std::this_thread::sleep_for(std::chrono::milliseconds(30));
        continue;
      }
      cv::Mat canvas;
      {
        std::lock_guard<std::mutex> l1(lab_mutex);
        std::lock_guard<std::mutex> lock(sh.mutex);
        canvas = compose(sh.view, lab, sh, source_name);
      }
      cv::imshow(title, canvas);
      const int k = cv::waitKey(30);
      if (k >= 0) {
        std::lock_guard<std::mutex> lock(sh.mutex);
        sh.keys.push_back(static_cast<char>(k & 0xff));
      }
      if (cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) < 1) sh.quit = true;  // window closed
    }
    if (runner) runner->stop();
    sub.reset();
    if (!headless) {
      // Show the final state once more so a screenshot of the display (xwd) sees it too.
      cv::Mat canvas;
      {
        std::lock_guard<std::mutex> l1(lab_mutex);
        std::lock_guard<std::mutex> lock(sh.mutex);
        canvas = compose(sh.view, lab, sh, source_name);
      }
      cv::imshow(title, canvas);
      cv::waitKey(50);
    }
    std::lock_guard<std::mutex> lock(lab_mutex);
    take_screenshot(screenshot);
    lab.close();
    std::printf("%s: %d samples", output.c_str(), lab.total());
    for (int c = 0; c < kNumEventClasses; ++c) {
      std::printf(" %s=%d", std::string(event_name(static_cast<EventClass>(c))).c_str(),
                  lab.count(static_cast<EventClass>(c)));
    }
    std::printf(" (delay %d frames, %llu frames seen)\n", lo.delay_frames,
                static_cast<unsigned long long>(lab.frames_seen()));
    if (!headless) cv::destroyAllWindows();
    return 0;
  });
}
