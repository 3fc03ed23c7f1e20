#include "pictures.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tactile/core/error.hpp"
#include "tactile/core/progress.hpp"
#include "tactile/tracking/interpolate.hpp"
#include "tactile/tracking/pipeline.hpp"
#include "tactile/tracking/visualize.hpp"

namespace tactile::simtool {
namespace {

cv::Mat to_bgr(const cv::Mat& img) {
  if (img.channels() == 3) return img;
  cv::Mat out;
  cv::cvtColor(img, out, cv::COLOR_GRAY2BGR);
  return out;
}

void put(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45, cv::Scalar colour = {255, 255, 255}) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

std::filesystem::path write_sheet(sim::EpisodeGenerator& gen, EventClass label, const SheetOptions& opt,
                                  const std::filesystem::path& dir) {
  if (opt.episodes < 1 || opt.columns < 2 || opt.tile_width < 80) {
    throw InvalidInput("sheet: need at least 1 episode, 2 columns and tiles of 80 px");
  }
  const auto& sensor = gen.simulator().sensor();
  const int tw = opt.tile_width;
  const int th = tw * sensor.height / sensor.width;
  const int gap = 4, label_w = 110, header_h = 34, caption_h = 22;
  const int cols = opt.columns;
  const int width = label_w + cols * (tw + gap);
  const int nrows = opt.tracked ? 4 : 3;
  const int block_h = caption_h + nrows * (th + gap);
  cv::Mat sheet(header_h + opt.episodes * block_h + 26, width, CV_8UC3, cv::Scalar(32, 32, 32));
  put(sheet,
      std::string(event_name(label)) + "  -  simulated FingerVision " + std::to_string(sensor.width) + "x" +
          std::to_string(sensor.height) + ", 30 Hz, the labelled 1 s window",
      {8, 23}, 0.6);
  for (int e = 0; e < opt.episodes; ++e) {
    const sim::Episode ep = gen.generate(label, opt.seed + static_cast<uint64_t>(e) * 7919);
    const int y0 = header_h + e * block_h;
    put(sheet, ep.script.description, {8, y0 + 16}, 0.45, {200, 230, 255});
    const int n = static_cast<int>(ep.truth.size()) - ep.window_begin;
    float vmax = 0.5f;  // HSV scale: the episode's largest displacement, at least 0.5 px
    for (int i = ep.window_begin; i < static_cast<int>(ep.truth.size()); ++i) {
      const auto& f = ep.truth[static_cast<size_t>(i)].field;
      for (size_t k = 0; k < f.size(); ++k) vmax = std::max(vmax, std::hypot(f.dx[k], f.dy[k]));
    }
    const char* rows[4] = {"camera", "truth x3", "HSV field", "tracked"};
    for (int r = 0; r < nrows; ++r) put(sheet, rows[r], {8, y0 + caption_h + r * (th + gap) + th / 2});
    std::vector<Field> measured;
    if (opt.tracked) {
      tracking::Pipeline pipeline;
      for (const auto& img : ep.images) measured.push_back(pipeline.process(img).field);
    }
    char scale[48];
    std::snprintf(scale, sizeof scale, "|d|max %.2f px", static_cast<double>(vmax));
    put(sheet, scale, {8, y0 + caption_h + 2 * (th + gap) + th / 2 + 18}, 0.38);
    for (int c = 0; c < cols; ++c) {
      const int wi = static_cast<int>(std::lround(static_cast<double>(c) * (n - 1) / (cols - 1)));
      const size_t fi = static_cast<size_t>(ep.window_begin + wi);
      const auto& truth = ep.truth[fi];
      const int x = label_w + c * (tw + gap);
      cv::Mat raw = to_bgr(ep.images[fi]);
      cv::Mat tile;
      cv::resize(raw, tile, {tw, th}, 0, 0, cv::INTER_AREA);
      tile.copyTo(sheet(cv::Rect(x, y0 + caption_h, tw, th)));
      // Ground truth: markers and the field's arrows on the camera frame.
      cv::Mat over = raw.clone();
      tracking::ArrowOptions ao;
      ao.scale = 3.f;
      ao.step = 2;
      ao.thickness = std::max(1, sensor.width / 160);
      tracking::draw_field_arrows(over, truth.field, ao);
      cv::resize(over, tile, {tw, th}, 0, 0, cv::INTER_AREA);
      tile.copyTo(sheet(cv::Rect(x, y0 + caption_h + th + gap, tw, th)));
      tracking::HsvOptions ho;
      ho.max_magnitude = vmax;
      ho.size = {th, th};
      const cv::Mat hsv = tracking::field_to_hsv(truth.field, ho);
      cv::Mat cell(th, tw, CV_8UC3, cv::Scalar(0, 0, 0));
      hsv.copyTo(cell(cv::Rect((tw - th) / 2, 0, th, th)));
      cell.copyTo(sheet(cv::Rect(x, y0 + caption_h + 2 * (th + gap), tw, th)));
      if (opt.tracked) {
        cell.setTo(cv::Scalar::all(0));
        tracking::field_to_hsv(measured[fi], ho).copyTo(cell(cv::Rect((tw - th) / 2, 0, th, th)));
        cell.copyTo(sheet(cv::Rect(x, y0 + caption_h + 3 * (th + gap), tw, th)));
      }
      char t[48];
      std::snprintf(t, sizeof t, "t=%.2f s%s", wi / gen.options().fps, truth.state.in_contact ? "" : " (free)");
      put(sheet, t, {x + 4, y0 + caption_h + 14}, 0.4);
    }
  }
  put(sheet, "HSV: hue = direction (red +x, clockwise on screen), value = magnitude; arrows x3; tactile-sim sheet",
      {8, sheet.rows - 9}, 0.4, {180, 180, 180});
  std::filesystem::create_directories(dir);
  const auto path = dir / ("sheet_" + std::string(event_name(label)) + ".png");
  if (!cv::imwrite(path.string(), sheet, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw IoError("sheet: cannot write " + path.string());
  return path;
}

int write_video(sim::EpisodeGenerator& gen, const std::vector<EventClass>& classes, const VideoOptions& opt,
                const std::filesystem::path& file) {
  if (classes.empty()) throw InvalidInput("video: no classes given");
  if (opt.episodes_per_class < 1) throw InvalidInput("video: --episodes must be at least 1");
  const std::string ext = file.extension().string();
  int fourcc = 0;
  if (ext == ".avi") {
    fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else if (ext == ".mp4" || ext == ".m4v") {
    fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else {
    throw InvalidInput("video: output '" + file.string() + "' must end in .avi, .mp4 or .m4v");
  }
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const auto& s = gen.simulator().sensor();
  const bool colour = gen.simulator().config().render.encoding == sim::Encoding::Bgr8;
  cv::VideoWriter vw(file.string(), cv::CAP_FFMPEG, fourcc, opt.fps, cv::Size(s.width, s.height), colour);
  if (!vw.isOpened()) throw IoError("video: cannot open '" + file.string() + "' for writing (OpenCV/FFmpeg)");
  std::ofstream csv;
  if (!opt.truth_csv.empty()) {
    if (opt.truth_csv.has_parent_path()) std::filesystem::create_directories(opt.truth_csv.parent_path());
    csv.open(opt.truth_csv);
    if (!csv) throw IoError("video: cannot write ground truth '" + opt.truth_csv.string() + "'");
    csv << "frame,episode,label,in_window,marker,ref_x,ref_y,x,y,visible\n";
  }
  std::optional<ProgressBar> bar;
  if (!opt.quiet) bar.emplace("video", classes.size() * static_cast<uint64_t>(opt.episodes_per_class));
  int frames = 0, episode = 0;
  for (int k = 0; k < opt.episodes_per_class; ++k) {
    for (const EventClass c : classes) {
      const sim::Episode ep = gen.generate(c, opt.seed + static_cast<uint64_t>(episode) * 104729);
      for (size_t i = 0; i < ep.images.size(); ++i) {
        vw.write(ep.images[i]);
        if (csv) {
          const auto& t = ep.truth[i];
          for (size_t m = 0; m < t.marker_px.size(); ++m) {
            csv << frames << ',' << episode << ',' << event_name(c) << ','
                << (static_cast<int>(i) >= ep.window_begin) << ',' << m << ',' << t.marker_ref_px[m].x << ','
                << t.marker_ref_px[m].y << ',' << t.marker_px[m].x << ',' << t.marker_px[m].y << ','
                << static_cast<int>(t.marker_visible[m]) << '\n';
          }
        }
        ++frames;
      }
      ++episode;
      if (bar) bar->tick(1, std::string(event_name(c)));
    }
  }
  if (bar) bar->finish();
  vw.release();
  if (csv) {
    csv.close();
    if (!csv) throw IoError("video: writing ground truth '" + opt.truth_csv.string() + "' failed");
  }
  return frames;
}

namespace {

struct Peak {
  float norm = 0.f;  // largest vector, px
  int row = 0, col = 0;
};
// The largest vector of a field, or of the difference a - b when b is given.
Peak peak(const Field& a, const Field* b = nullptr) {
  Peak p;
  const int cols = std::max(a.cols, 1);
  for (size_t c = 0; c < a.size(); ++c) {
    const float v = b ? std::hypot(a.dx[c] - b->dx[c], a.dy[c] - b->dy[c]) : std::hypot(a.dx[c], a.dy[c]);
    if (v > p.norm) p = {v, static_cast<int>(c) / cols, static_cast<int>(c) % cols};
  }
  return p;
}

double rms_difference(const Field& a, const Field& b) {
  double se = 0;
  const size_t n = std::min(a.size(), b.size());
  for (size_t c = 0; c < n; ++c) {
    const double ex = a.dx[c] - b.dx[c], ey = a.dy[c] - b.dy[c];
    se += ex * ex + ey * ey;
  }
  return n ? std::sqrt(se / static_cast<double>(n)) : 0.0;
}

// The true marker each reference marker stands for: the nearest true rest position within 0.3 spacings (as the
// acceptance tests match them), -1 for none (a scene spot taken for a marker).
std::vector<int> match_reference(std::span<const cv::Point2f> reference, const sim::FrameTruth& t, float spacing) {
  std::vector<int> match(reference.size(), -1);
  for (size_t i = 0; i < reference.size(); ++i) {
    float best = 0.3f * spacing;
    for (size_t j = 0; j < t.marker_ref_px.size(); ++j) {
      const cv::Point2f d = reference[i] - t.marker_ref_px[j];
      if (std::hypot(d.x, d.y) < best) {
        best = std::hypot(d.x, d.y);
        match[i] = static_cast<int>(j);
      }
    }
  }
  return match;
}

// Per reference marker whose displacement (as the field uses it) is more than 1 px off its true marker's, or that
// stands for no marker: its true marker, the tracker's verdict, the errors, the correlation of the disc at the
// tracked position and the neighbours' fit residual; worst first, at most `rows`.
void print_markers(const tracking::MarkerTracker& trk, const cv::Mat& image, const sim::FrameTruth& t, int rows) {
  const auto ref = trk.reference();
  const auto pos = trk.positions();
  const auto fpos = trk.field_positions();
  const auto trk_ok = trk.tracked();
  const auto checks = trk.checks();
  const auto match = match_reference(ref, t, trk.spacing());
  const cv::Mat grey = tracking::to_grey(image);
  struct Row {
    size_t i;
    float err;
  };
  std::vector<Row> bad;
  for (size_t i = 0; i < ref.size(); ++i) {
    if (match[i] < 0) {
      bad.push_back({i, 1e9f});
      continue;
    }
    const auto j = static_cast<size_t>(match[i]);
    const cv::Point2f e = (fpos[i] - ref[i]) - (t.marker_px[j] - t.marker_ref_px[j]);
    if (std::hypot(e.x, e.y) > 1.f) bad.push_back({i, std::hypot(e.x, e.y)});
  }
  std::sort(bad.begin(), bad.end(), [](const Row& a, const Row& b) { return a.err > b.err; });
  std::printf("    markers off their true displacement by > 1 px (of %zu): %zu\n", ref.size(), bad.size());
  if (bad.empty()) return;
  std::printf("    %4s  %-15s %4s %3s  %-8s %-13s %-13s %8s %8s %8s %6s %6s %6s\n", "ref", "ref px", "true", "vis",
              "check", "disp px", "true disp px", "disp err", "pos err", "ref err", "ncc", "resid", "spread");
  for (size_t k = 0; k < bad.size() && static_cast<int>(k) < rows; ++k) {
    const size_t i = bad[k].i;
    const auto d = trk.detector().refine(grey, pos[i], 1.f, trk.marker_radius());
    const tracking::MarkerCheckInfo c = i < checks.size() ? checks[i] : tracking::MarkerCheckInfo{};
    const std::string check(i < checks.size() ? tracking::check_name(c.check) : (trk_ok[i] ? "tracked" : "filled"));
    const auto xy = [](cv::Point2f p) {
      char b[32];
      std::snprintf(b, sizeof b, "(%.1f,%.1f)", static_cast<double>(p.x), static_cast<double>(p.y));
      return std::string(b);
    };
    const std::string at = xy(ref[i]), disp = xy(fpos[i] - ref[i]);
    if (match[i] < 0) {
      std::printf("    %4zu  %-15s %4s %3s  %-8s %-13s %-13s %8s %8s %8s %6.2f %6.2f %6.2f\n", i, at.c_str(), "-", "-",
                  check.c_str(), disp.c_str(), "-", "-", "-", "-", d ? static_cast<double>(d->score) : 0.0,
                  static_cast<double>(c.residual), static_cast<double>(c.spread));
      continue;
    }
    const auto j = static_cast<size_t>(match[i]);
    const cv::Point2f pe = pos[i] - t.marker_px[j], re = ref[i] - t.marker_ref_px[j];
    std::printf("    %4zu  %-15s %4zu %3d  %-8s %-13s %-13s %8.2f %8.2f %8.2f %6.2f %6.2f %6.2f\n", i, at.c_str(), j,
                static_cast<int>(t.marker_visible[j]), check.c_str(), disp.c_str(),
                xy(t.marker_px[j] - t.marker_ref_px[j]).c_str(), static_cast<double>(bad[k].err),
                static_cast<double>(std::hypot(pe.x, pe.y)), static_cast<double>(std::hypot(re.x, re.y)),
                d ? static_cast<double>(d->score) : 0.0, static_cast<double>(c.residual),
                static_cast<double>(c.spread));
  }
}

}  // namespace

void print_tracked_fields(const sim::Episode& ep, const std::filesystem::path& picture, int markers) {
  if (ep.images.empty()) throw InvalidInput("print_tracked_fields: the episode has no images (rendering was off)");
  const auto truth = ep.window_fields();
  // Two passes over the episode (the pipeline is deterministic): the first finds the frames whose field is
  // farthest from the true markers' field, the second prints them and, with markers > 0, the worst markers of the
  // `markers` worst frames.
  std::vector<double> marker_rms;
  for (int pass = 0; pass < (markers > 0 ? 2 : 1); ++pass) {
    std::vector<size_t> detail;  // window frames to detail (pass 1)
    if (pass == 1) {
      std::vector<size_t> order(marker_rms.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return marker_rms[a] > marker_rms[b]; });
      order.resize(std::min(order.size(), static_cast<size_t>(markers)));
      detail = order;
      std::printf("  worst frames, by the field's RMS difference from the true markers' field:\n");
    }
    tracking::Pipeline pipeline;
    tracking::FrameResult r;
    if (pass == 0) {
      std::printf(
          "  frame  true max px  markers' max px  tracked max px (cell)  RMS diff px  vs markers px  "
          "largest error px (cell)  tracked/filled/expected  status\n");
    }
    double worst = -1;
    cv::Mat worst_picture;
    for (size_t i = 0; i < ep.images.size(); ++i) {
      pipeline.process(ep.images[i], r);
      if (static_cast<int>(i) < ep.window_begin) continue;
      const size_t k = i - static_cast<size_t>(ep.window_begin);
      if (k >= truth.size()) break;
      const Field& t = truth[k];
      const auto& tr = ep.truth[i];
      // The field of all true markers through the same interpolation (what a perfect tracker would produce;
      // the simulator's field samples the physics between the markers too).
      const Field tm =
          tracking::interpolate_field(tr.marker_ref_px, tr.marker_px, {},
                                      tracking::GridSpec::from_bounds(r.field.bounds, r.field.rows, r.field.cols));
      const double rms = rms_difference(r.field, t), rms_m = rms_difference(r.field, tm);
      if (pass == 1) {
        if (std::find(detail.begin(), detail.end(), k) == detail.end()) continue;
        const Peak e = peak(r.field, &tm);
        std::printf("  window frame %zu: RMS vs markers %.3f px, largest error %.2f px at (%d,%d)\n", k, rms_m,
                    static_cast<double>(e.norm), e.row, e.col);
        print_markers(pipeline.tracker(), ep.images[i], tr, 16);
        continue;
      }
      marker_rms.push_back(rms_m);
      if (!picture.empty() && rms > worst) {
        // The frame whose tracked field is farthest from the truth: markers (green tracked, red filled, a line
        // from the reference; blue: the true positions) over the image.
        worst = rms;
        const cv::Mat& img = ep.images[i];
        if (img.channels() == 1)
          cv::cvtColor(img, worst_picture, cv::COLOR_GRAY2BGR);
        else
          worst_picture = img.clone();
        for (size_t m = 0; m < tr.marker_px.size(); ++m)
          cv::circle(worst_picture, tr.marker_px[m], 5,
                     tr.marker_visible[m] ? cv::Scalar(255, 0, 0) : cv::Scalar(255, 200, 0), 1, cv::LINE_AA);
        const auto& trk = pipeline.tracker();
        tracking::draw_markers(worst_picture, trk.positions(), trk.tracked(), trk.reference(), 3);
        cv::putText(worst_picture,
                    "window frame " + std::to_string(k) + ", field RMS diff " + std::to_string(rms) + " px", {8, 20},
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 255, 255}, 1, cv::LINE_AA);
      }
      const Peak tracked = peak(r.field), err = peak(r.field, &tm);
      std::printf("  %5zu  %11.2f  %15.2f  %14.2f (%2d,%2d)  %11.3f  %13.3f  %15.2f (%2d,%2d)  %7d/%d/%d  %s%s%s\n", k,
                  static_cast<double>(peak(t).norm), static_cast<double>(peak(tm).norm),
                  static_cast<double>(tracked.norm), tracked.row, tracked.col, rms, rms_m,
                  static_cast<double>(err.norm), err.row, err.col, r.stats.tracked, r.stats.filled, r.stats.expected,
                  std::string(tracking::status_name(r.stats.status)).c_str(), r.stats.message.empty() ? "" : ": ",
                  r.stats.message.c_str());
    }
    if (pass == 0 && !picture.empty() && !worst_picture.empty()) {
      if (!cv::imwrite(picture.string(), worst_picture)) throw IoError("cannot write " + picture.string());
      std::printf("  worst frame: %s\n", picture.string().c_str());
    }
  }
}

}  // namespace tactile::simtool
