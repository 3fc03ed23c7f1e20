#include "plot.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include "tactile/core/error.hpp"

namespace tactile::grasp_tool {
namespace {

const cv::Scalar kClassColour[kNumEventClasses] = {
    {40, 40, 220},   // translational slip: red
    {200, 60, 200},  // rotational slip: magenta
    {0, 140, 255},   // rolling: orange
    {60, 170, 60},   // stable: green
    {200, 200, 200}, // noncontact: light grey
    {220, 140, 20},  // making contact: blue
    {120, 120, 0},   // breaking contact: teal
};

struct Panel {
  cv::Rect r;
  double t0, t1, y0, y1;
  int px(double t) const { return r.x + static_cast<int>(std::lround((t - t0) / (t1 - t0) * r.width)); }
  int py(double y) const { return r.y + r.height - static_cast<int>(std::lround((y - y0) / (y1 - y0) * r.height)); }
};

void frame(cv::Mat& img, const Panel& p, const std::string& label, int ticks) {
  cv::rectangle(img, p.r, {0, 0, 0}, 1);
  cv::putText(img, label, {p.r.x + 6, p.r.y + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  for (int i = 0; i <= ticks; ++i) {
    const double y = p.y0 + (p.y1 - p.y0) * i / ticks;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", y);
    cv::putText(img, buf, {p.r.x - 52, p.py(y) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {60, 60, 60}, 1, cv::LINE_AA);
    cv::line(img, {p.r.x, p.py(y)}, {p.r.x + p.r.width, p.py(y)}, {230, 230, 230}, 1);
  }
}

void curve(cv::Mat& img, const Panel& p, const std::vector<grasp::TrialSample>& log,
           const std::function<double(const grasp::TrialSample&)>& f, cv::Scalar colour, int thickness = 2) {
  std::vector<cv::Point> pts;
  pts.reserve(log.size());
  for (const auto& s : log) {
    const double y = std::clamp(f(s), p.y0, p.y1);
    pts.emplace_back(p.px(s.t), p.py(y));
  }
  if (pts.size() >= 2) cv::polylines(img, pts, false, colour, thickness, cv::LINE_AA);
}

void legend(cv::Mat& img, cv::Point at, const std::vector<std::pair<std::string, cv::Scalar>>& items) {
  for (const auto& [name, c] : items) {
    cv::line(img, at + cv::Point(0, -4), at + cv::Point(18, -4), c, 3);
    cv::putText(img, name, at + cv::Point(22, 0), cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    at.x += 30 + static_cast<int>(name.size()) * 8;
  }
}

}  // namespace

void plot_trial(const grasp::TrialResult& trial, const std::string& title, const std::string& path) {
  if (trial.log.empty()) throw InvalidInput("plot of trial '" + trial.object + "': the trial has no log");
  const int W = 1200, H = 860, L = 80, R = 30;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t0 = 0.0, t1 = trial.log.back().t;
  double omax = 0, fmax = 1, lmax = 1;
  for (const auto& s : trial.log) {
    omax = std::max({omax, s.opening_mm, std::min(85.0, s.target_mm)});
    fmax = std::max({fmax, s.force_n, s.force_limit_n});
    lmax = std::max(lmax, s.lift_mm);
  }
  cv::putText(img, title, {L, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.65, {0, 0, 0}, 1, cv::LINE_AA);
  Panel po{{L, 50, W - L - R, 200}, t0, t1, 0.0, std::ceil(omax / 10.0) * 10.0};
  Panel pf{{L, 290, W - L - R, 200}, t0, t1, 0.0, std::ceil(fmax / 10.0) * 10.0};
  Panel pl{{L, 530, W - L - R, 140}, t0, t1, 0.0, std::ceil(lmax / 10.0) * 10.0};
  frame(img, po, "opening [mm]", 4);
  frame(img, pf, "force [N]", 4);
  frame(img, pl, "object lift [mm]", 2);
  curve(img, po, trial.log, [](const auto& s) { return std::min(85.0, s.target_mm); }, {160, 160, 160}, 1);
  curve(img, po, trial.log, [](const auto& s) { return s.opening_mm; }, {200, 80, 0});
  legend(img, {po.r.x + 200, po.r.y + 16}, {{"opening", {200, 80, 0}}, {"target", {160, 160, 160}}});
  curve(img, pf, trial.log, [](const auto& s) { return s.force_limit_n; }, {160, 160, 160}, 1);
  curve(img, pf, trial.log, [](const auto& s) { return s.force_n; }, {30, 30, 200});
  curve(img, pf, trial.log, [&](const auto& s) { return s.load_kg * 9.81; }, {40, 150, 40});
  legend(img, {pf.r.x + 200, pf.r.y + 16},
         {{"normal force", {30, 30, 200}}, {"force limit", {160, 160, 160}}, {"load m*g", {40, 150, 40}}});
  curve(img, pl, trial.log, [](const auto& s) { return s.lift_mm; }, {120, 60, 120});
  // Event strips: what the controller was told, and the simulation truth.
  const int sy = 700, sh = 26;
  auto strip = [&](int y, const std::string& label) {
    cv::putText(img, label, {8, y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    cv::rectangle(img, cv::Rect(L, y, W - L - R, sh), {0, 0, 0}, 1);
  };
  for (size_t i = 0; i + 1 < trial.log.size(); ++i) {
    const auto& s = trial.log[i];
    cv::rectangle(img, cv::Rect(po.px(s.t), sy + sh + 8, std::max(1, po.px(trial.log[i + 1].t) - po.px(s.t)), sh),
                  kClassColour[static_cast<int>(s.truth)], cv::FILLED);
  }
  for (size_t i = 0; i < trial.events.size(); ++i) {
    const auto& e = trial.events[i];
    const double te = (i + 1 < trial.events.size()) ? trial.events[i + 1].time_s : t1;
    cv::rectangle(img, cv::Rect(po.px(e.time_s), sy + (e.sensor == trial.events.front().sensor ? 0 : sh / 2),
                                std::max(1, po.px(te) - po.px(e.time_s)), sh / 2),
                  kClassColour[static_cast<int>(e.cls)], cv::FILLED);
  }
  strip(sy, "events");
  strip(sy + sh + 8, "truth");
  for (double tt : trial.tighten_times_s) {
    for (const Panel* p : {&po, &pf}) cv::line(img, {p->px(tt), p->r.y}, {p->px(tt), p->r.y + p->r.height}, {0, 0, 0}, 1);
  }
  // Time axis and class legend.
  for (int s = 0; s <= static_cast<int>(t1); ++s) {
    cv::putText(img, std::to_string(s), {po.px(s) - 4, sy + 2 * sh + 28}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "time [s]   (vertical lines: tightenings)", {W / 2 - 120, sy + 2 * sh + 46}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, {0, 0, 0}, 1, cv::LINE_AA);
  std::vector<std::pair<std::string, cv::Scalar>> items;
  for (int c = 0; c < kNumEventClasses; ++c) items.emplace_back(std::string(kEventNames[c]), kClassColour[c]);
  legend(img, {L, H - 14}, items);
  if (!cv::imwrite(path, img)) throw IoError("cannot write the plot '" + path + "'");
}

}  // namespace tactile::grasp_tool
