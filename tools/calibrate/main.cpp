// tactile-calibrate: measures a sensor's marker model on its footage and writes a sensor profile (docs/tracking.md).
//   tactile calibrate VIDEO|CAMERA [-o PROFILE.yaml] [--png PICTURE.png] [--frames N] [--first SECONDS] ...
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/tracking/calibrate.hpp"
#include "tactile/tracking/profile.hpp"

namespace {

using namespace tactile;
using namespace tactile::tracking;

bool is_index(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

// The frames to calibrate on: `count` spread over the video (or over its first `first_s` seconds); from a camera, the
// frames of the first `first_s` seconds (2 s by default).
std::vector<cv::Mat> read_frames(const std::string& src, int count, double first_s, double& fps) {
  cv::VideoCapture cap;
  const bool camera = is_index(src);
  if (camera) {
    cap.open(std::stoi(src));
  } else {
    if (!std::filesystem::exists(src)) throw IoError("calibrate: " + src + " does not exist");
    cap.open(src);
  }
  if (!cap.isOpened()) throw IoError(std::string("calibrate: cannot open ") + (camera ? "camera " : "") + src);
  fps = cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1000)) fps = 30.0;
  long total = camera ? 0 : static_cast<long>(cap.get(cv::CAP_PROP_FRAME_COUNT));
  long limit = total > 0 ? total : static_cast<long>(fps * (first_s > 0 ? first_s : 2.0));
  if (first_s > 0) limit = std::min(limit, std::max(1L, static_cast<long>(first_s * fps)));
  std::vector<long> want;
  for (int k = 0; k < count; ++k) {
    want.push_back(count == 1 ? 0 : k * (limit - 1) / std::max(1, count - 1));
  }
  std::vector<cv::Mat> out;
  cv::Mat f;
  size_t next = 0;
  for (long i = 0; i < limit && next < want.size(); ++i) {
    if (!cap.read(f) || f.empty()) break;
    while (next < want.size() && want[next] == i) {
      out.push_back(f.clone());
      ++next;
    }
  }
  if (out.empty()) throw IoError("calibrate: no frame could be read from " + src);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile-calibrate", [&] {
    CLI::App app{"Measures a tactile sensor's markers (polarity, radius over the image, lattice and spacing, gel region,\n"
                 "lighting) on its footage and writes a sensor profile that tactile track, the camera and the\n"
                 "displacement services read (--profile / profile=). See docs/tracking.md."};
    std::string source, out, png, name, description, polarity = "auto";
    int frames = 12;
    double first_s = 0;
    app.add_option("source", source, "Video file (.mp4/.m4v/.avi) or camera index (0, 1, ...)")->required();
    app.add_option("-o,--output", out, "Write the profile (YAML) here");
    app.add_option("--png", png, "Write a picture of the markers found and the gel region");
    app.add_option("--name", name, "Profile name (default: the file name without extension)");
    app.add_option("--description", description, "Profile description");
    app.add_option("--frames", frames, "Frames analysed, spread over the footage")->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--first", first_s, "Only the first SECONDS of the footage (a camera: 2 s by default; 0: all)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--polarity", polarity, "Markers darker or brighter than the gel")->capture_default_str()
        ->check(CLI::IsMember({"auto", "dark", "bright"}));
    cli::parse(app, argc, argv);

    double fps = 0;
    const auto imgs = read_frames(source, frames, first_s, fps);
    CalibrationOptions o;
    o.max_frames = frames;
    if (polarity != "auto") o.polarity = parse_polarity(polarity);
    const Calibration cal = calibrate(imgs, o);
    for (const auto& t : cal.tries) {
      std::printf("%-6s markers: %d blobs in %d frames, %d steady, %d on a lattice (%d at completed sites), order %.2f\n",
                  std::string(polarity_name(t.polarity)).c_str(), t.blobs, cal.frames, t.candidates, t.markers,
                  t.completed, t.order);
    }
    std::printf("model: %s\n", describe(cal.model).c_str());
    SensorProfile p;
    p.name = name.empty() ? std::filesystem::path(out.empty() ? source : out).stem().string() : name;
    p.description = description.empty() ? "calibrated on " + std::filesystem::path(source).filename().string()
                                        : description;
    p.model = cal.model;
    p.fps = fps;
    if (!out.empty()) {
      write_profile_file(p, out);
      std::printf("wrote %s\n", out.c_str());
    }
    if (!png.empty()) {
      if (!cv::imwrite(png, draw_calibration(imgs.front(), cal))) throw IoError("cannot write " + png);
      std::printf("wrote %s\n", png.c_str());
    }
    if (out.empty() && png.empty()) std::fputs(profile_yaml(p).c_str(), stdout);
    return 0;
  });
}
