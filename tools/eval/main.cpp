// tactile eval: the paper's Tables 1 and 2 for trained models, on the validation split and on held-out
// objects, with the Eigen inference the services use (no libtorch here), plus PNG figures.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <cctype>
#include <set>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/progress.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/eval/metrics.hpp"
#include "tactile/nn/nn.hpp"

namespace fs = std::filesystem;
using namespace tactile;

namespace {

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string info(const nn::ModelSpec& s, const std::string& k, const std::string& dflt = "-") {
  const auto it = s.info.find(k);
  return it == s.info.end() ? dflt : it->second;
}

// Median wall time of fn over `runs` calls, ms.
template <typename F>
double median_ms(int runs, F&& fn) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::nth_element(t.begin(), t.begin() + static_cast<ptrdiff_t>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

cv::Mat hsv_field(const Field& f, float vmax, int scale) {
  cv::Mat hsv(f.rows, f.cols, CV_8UC3);
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.cols; ++c) {
      const float dx = f.x(r, c), dy = f.y(r, c);
      const float ang = std::atan2(dy, dx);  // -pi..pi
      const float h = (ang < 0 ? ang + 2.f * static_cast<float>(M_PI) : ang) / (2.f * static_cast<float>(M_PI)) * 180.f;
      const float v = std::min(1.f, std::hypot(dx, dy) / std::max(vmax, 1e-6f));
      hsv.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(std::min(179.f, h)), 255, static_cast<uchar>(v * 255.f));
    }
  cv::Mat bgr, big;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  cv::resize(bgr, big, cv::Size(f.cols * scale, f.rows * scale), 0, 0, cv::INTER_NEAREST);
  return big;
}

void write_png(const fs::path& p, const cv::Mat& m) {
  if (!cv::imwrite(p.string(), m)) throw IoError("cannot write '" + p.string() + "'");
}

cv::Mat confusion_png(const std::vector<std::vector<int>>& cm, const std::string& title) {
  const int n = static_cast<int>(cm.size()), cell = 70, left = 170, top = 70;
  cv::Mat img(top + n * cell + 160, left + n * cell + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {10, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "rows: true class, columns: predicted class", {10, 52}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              {60, 60, 60}, 1, cv::LINE_AA);
  for (int t = 0; t < n; ++t) {
    int support = 0;
    for (int p = 0; p < n; ++p) support += cm[static_cast<size_t>(t)][static_cast<size_t>(p)];
    cv::putText(img, std::string(kEventNames[static_cast<size_t>(t)]), {5, top + t * cell + cell / 2 + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    for (int p = 0; p < n; ++p) {
      const int v = cm[static_cast<size_t>(t)][static_cast<size_t>(p)];
      const double frac = support > 0 ? static_cast<double>(v) / support : 0.0;
      const cv::Rect r(left + p * cell, top + t * cell, cell - 2, cell - 2);
      cv::rectangle(img, r, cv::Scalar(255 - 200 * frac, 255 - 120 * frac, 255 - 30 * frac), cv::FILLED);
      cv::putText(img, std::to_string(v), {r.x + 12, r.y + cell / 2 + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  frac > 0.5 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  for (int p = 0; p < n; ++p) {
    cv::Mat label(20, 150, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, std::string(kEventNames[static_cast<size_t>(p)]), {2, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                {0, 0, 0}, 1, cv::LINE_AA);
    cv::Mat rot;
    cv::rotate(label, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    rot.copyTo(img(cv::Rect(left + p * cell + cell / 2 - 10, top + n * cell + 2, 20, 150)));
  }
  return img;
}

struct Curve {
  std::vector<double> epoch, train_loss, val_loss, val_acc;
};
Curve parse_history(const std::string& csv) {
  Curve c;
  std::stringstream ss(csv);
  std::string line;
  std::getline(ss, line);
  while (std::getline(ss, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string tok; std::getline(ls, tok, ',');) v.push_back(std::stod(tok));
    if (v.size() < 7) continue;
    c.epoch.push_back(v[0]);
    c.train_loss.push_back(v[1]);
    c.val_loss.push_back(v[3]);
    c.val_acc.push_back(v[4]);
  }
  return c;
}

cv::Mat curves_png(const Curve& c, const std::string& title, bool with_acc) {
  const int W = 720, H = 400, L = 70, R = 20, T = 40, B = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  if (c.epoch.empty()) return img;
  double lo = 1e300, hi = -1e300;
  for (const auto* s : {&c.train_loss, &c.val_loss})
    for (double v : *s) lo = std::min(lo, v), hi = std::max(hi, v);
  if (with_acc) lo = std::min(lo, 0.0), hi = std::max(hi, 1.0);
  if (hi - lo < 1e-12) hi = lo + 1;
  const double e0 = c.epoch.front(), e1 = std::max(c.epoch.back(), e0 + 1);
  auto px = [&](double e, double v) {
    return cv::Point(L + static_cast<int>((e - e0) / (e1 - e0) * (W - L - R)),
                     H - B - static_cast<int>((v - lo) / (hi - lo) * (H - T - B)));
  };
  cv::rectangle(img, {L, T}, {W - R, H - B}, {0, 0, 0});
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (hi - lo) * k / 4;
    cv::putText(img, num("%.3g", v), {5, px(e0, v).y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  // Epoch ticks: every epoch while they fit, else every k-th.
  const int every = std::max(1, static_cast<int>(std::ceil((e1 - e0 + 1) / 15.0)));
  for (double e = e0; e <= c.epoch.back() + 1e-9; e += every) {
    const cv::Point p = px(e, lo);
    cv::line(img, p, {p.x, p.y + 5}, {0, 0, 0});
    cv::putText(img, num("%.0f", e), {p.x - 5, p.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::putText(img, "epoch", {W / 2 - 20, H - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  struct Series {
    const std::vector<double>* v;
    cv::Scalar col;
    std::string name;
  };
  std::vector<Series> series = {{&c.train_loss, {200, 80, 0}, "train loss"},
                                {&c.val_loss, {0, 0, 220}, with_acc ? "validation loss" : "validation future MSE (normalised)"}};
  if (with_acc) series.push_back({&c.val_acc, {0, 150, 0}, "validation accuracy"});
  for (const auto& sr : series) {
    const auto& v = *sr.v;
    for (size_t i = 1; i < v.size(); ++i) cv::line(img, px(c.epoch[i - 1], v[i - 1]), px(c.epoch[i], v[i]), sr.col, 2, cv::LINE_AA);
    if (v.size() == 1) cv::circle(img, px(c.epoch[0], v[0]), 3, sr.col, cv::FILLED);
  }
  // The legend where the curves leave room: of three heights (top, middle, bottom of the plot), the one whose box
  // the fewest curve points (sampled along each segment) fall into.
  const int lx = W - 340, lh = 18 * static_cast<int>(series.size()) + 8;
  const int candidates[3] = {T + 4, (T + H - B - lh) / 2, H - B - lh - 4};
  int best_y = candidates[0];
  long best_hits = -1;
  for (int y0 : candidates) {
    long hits = 0;
    for (const auto& sr : series) {
      const auto& v = *sr.v;
      for (size_t i = 1; i < v.size(); ++i)
        for (int k = 0; k <= 8; ++k) {
          const cv::Point2d a = px(c.epoch[i - 1], v[i - 1]), b = px(c.epoch[i], v[i]);
          const cv::Point2d q = a + (b - a) * (k / 8.0);
          if (q.x >= lx - 5 && q.x <= W - R && q.y >= y0 && q.y <= y0 + lh) ++hits;
        }
    }
    if (best_hits < 0 || hits < best_hits) best_hits = hits, best_y = y0;
  }
  for (size_t k = 0; k < series.size(); ++k)
    cv::putText(img, series[k].name, {lx, best_y + 16 + 18 * static_cast<int>(k)}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                series[k].col, 1, cv::LINE_AA);
  return img;
}

// At most n windows, evenly spaced over the split (files are usually ordered by class).
std::vector<const dataset::Sample*> thin(std::vector<const dataset::Sample*> v, int n) {
  if (n <= 0 || static_cast<int>(v.size()) <= n) return v;
  std::vector<const dataset::Sample*> r;
  for (int i = 0; i < n; ++i) r.push_back(v[static_cast<size_t>(static_cast<double>(i) * v.size() / n)]);
  return r;
}

struct Split {
  std::string name;
  dataset::Split split;
  std::string tag;  ///< in file names and the error list
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Evaluate trained models (tactile::nn, Eigen) on a tactile dataset: Markdown report with the "
               "paper's Tables 1 and 2 on the validation split and on held-out objects, plus PNG figures."};
  std::string data_path, out_dir = "eval";
  std::vector<std::string> classifiers, predictors;
  int timing_runs = 200, max_windows = 0, strips = 2;
  app.add_option("--dataset,-d", data_path, "dataset file")->required();
  app.add_option("--classifier,-c", classifiers, "classifier model file (repeatable)");
  app.add_option("--predictor,-p", predictors, "predictor model file (repeatable)");
  app.add_option("--out,-o", out_dir, "folder for report.md and the PNGs")->capture_default_str();
  app.add_option("--timing-runs", timing_runs, "forward passes timed per model (median reported)")->capture_default_str();
  app.add_option("--max-windows", max_windows, "evaluate at most this many windows per split (0: all)");
  app.add_option("--strips", strips, "predicted-vs-true strips per split")->capture_default_str();
  std::string errors_path;
  app.add_option("--errors", errors_path,
                 "write every misclassified window as CSV (model, split, object, seed, true, predicted, p); "
                 "`tactile sim describe -c TRUE SEED [--objects held_out]` tells what happens in it");
  std::string window_mse_path;
  app.add_option("--window-mse", window_mse_path,
                 "predictors: write every window's MSE and SSIM at frames 1..5 per model and baseline as CSV (model, "
                 "split, class, object, seed, mse_1..mse_5, ssim_1..ssim_5)");
  bool mirror_variant = false;
  app.add_flag("--mirror-average", mirror_variant,
               "predictors: also evaluate each one with the mirror average switched (on if the file has it off, off "
               "if on: the mean of the rollouts of the four mirror images, four times the forward time)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  log::init("tactile-eval");
  try {
    fs::create_directories(out_dir);
    spdlog::info("reading {}", data_path);
    const auto data = dataset::read_dataset(data_path);
    std::vector<std::pair<std::string, std::unique_ptr<nn::Classifier>>> clfs;
    std::vector<std::pair<std::string, std::unique_ptr<nn::Predictor>>> preds;
    for (const auto& p : classifiers) clfs.emplace_back(fs::path(p).stem().string(), nn::load_classifier(p));
    std::set<std::string> mirror_variants;
    for (const auto& p : predictors) {
      preds.emplace_back(fs::path(p).stem().string(), nn::load_predictor(p));
      if (!mirror_variant) continue;
      nn::ModelFile f = nn::read_model_file(p);
      const bool on = !f.spec.flag("mirror_average");
      f.spec.hyper["mirror_average"] = on ? 1 : 0;
      preds.emplace_back(fs::path(p).stem().string() + (on ? " + mirror average" : " without mirror average"),
                         nn::make_predictor(f));
      mirror_variants.insert(preds.back().first);  // the same weights and learning curve as the row before
    }

    // A model's label in the tables and the CSVs: its architecture, with the file's name where they differ
    // (several files of one architecture side by side).
    const auto model_label = [](const std::string& stem, const nn::ModelSpec& spec) {
      return stem == spec.arch ? spec.arch : stem + " (" + spec.arch + ")";
    };
    std::ostringstream md;
    md << "# Evaluation report\n\nDataset: `" << data_path << "` (" << data.samples.size() << " windows";
    for (const auto& [k, v] : data.metadata) md << "; " << k << ": " << v;
    md << ").\nInference: tactile::nn (Eigen, one thread), the library the services use. T_f is the median "
          "wall time of one forward pass (classifiers: one window; predictors: history + 5 horizons) over "
       << timing_runs << " runs on this machine.\n\n";

    const std::vector<Split> splits = {{"validation split", dataset::Split::Validation, "validation"},
                                       {"held-out objects", dataset::Split::HeldOut, "held_out"}};
    std::unique_ptr<std::ofstream> errors;
    std::unique_ptr<std::ofstream> window_mse;
    if (!window_mse_path.empty()) {
      window_mse = std::make_unique<std::ofstream>(window_mse_path);
      if (!*window_mse) throw IoError("cannot write " + window_mse_path);
      *window_mse << "model,split,class,object,seed,mse_1,mse_2,mse_3,mse_4,mse_5,ssim_1,ssim_2,ssim_3,ssim_4,ssim_5\n";
    }
    if (!errors_path.empty()) {
      errors = std::make_unique<std::ofstream>(errors_path);
      if (!*errors) throw IoError("cannot write " + errors_path);
      *errors << "model,split,object,seed,true,predicted,probability\n";
    }
    // ---- Table 1 ----
    for (const auto& sp : splits) {
      auto windows = thin(data.of_split(sp.split), max_windows);
      if (clfs.empty()) break;
      md << "## Table 1: classification, " << sp.name << " (" << windows.size() << " windows)\n\n"
         << "| Model | Acc (%) | Prec (%) | Rec (%) | F1 (%) | T_f (ms) | N_in | End epoch | Train CPU / wall (s) |\n"
         << "|---|---|---|---|---|---|---|---|---|\n";
      // Per object: windows, and per classifier the windows classified right (where the errors come from).
      std::map<std::string, std::pair<int, std::vector<int>>> per_object;
      for (const auto* s : windows) {
        auto& e = per_object[s->object];
        ++e.first;
        e.second.assign(clfs.size(), 0);
      }
      for (size_t ci = 0; ci < clfs.size(); ++ci) {
        auto& [name, clf] = clfs[ci];
        std::vector<std::vector<int>> cm(kNumEventClasses, std::vector<int>(kNumEventClasses, 0));
        const int stride = clf->spec().input.stride;
        ProgressBar bar(name + " " + sp.name, windows.size());
        for (const auto* s : windows) {
          const auto w = nn::resample_stream(s->frames, stride, clf->input_frames());
          const auto p = clf->probabilities(w);
          const auto predicted = nn::Classifier::most_likely(p);
          ++cm[static_cast<size_t>(s->label)][static_cast<size_t>(predicted)];
          if (predicted == s->label) ++per_object[s->object].second[ci];
          else if (errors) {
            *errors << name << "," << sp.tag << ","
                    << s->object << "," << s->seed << "," << event_name(s->label) << "," << event_name(predicted) << ","
                    << num("%.3f", p[static_cast<size_t>(predicted)]) << "\n";
          }
          bar.tick();
        }
        bar.finish();
        const auto sc = eval::scores(cm);
        double tf = 0;
        if (!windows.empty()) {
          const auto w = nn::resample_stream(windows.front()->frames, stride, clf->input_frames());
          tf = median_ms(timing_runs, [&] { (void)clf->probabilities(w); });
        }
        const auto& sp_ = clf->spec();
        md << "| " << model_label(clfs[ci].first, sp_) << " | " << num("%.2f", 100 * sc.accuracy) << " | " << num("%.2f", 100 * sc.macro_precision)
           << " | " << num("%.2f", 100 * sc.macro_recall) << " | " << num("%.2f", 100 * sc.macro_f1) << " | "
           << num("%.2f", tf) << " | " << sp_.input.n_in << " | " << info(sp_, "end_epoch") << " (best "
           << info(sp_, "best_epoch") << ") | " << info(sp_, "train_cpu_seconds") << " / " << info(sp_, "train_seconds")
           << " |\n";
        write_png(fs::path(out_dir) / ("confusion_" + name + "_" + sp.tag + ".png"),
                  confusion_png(cm, name + ", " + sp.name + ", acc " + num("%.2f", 100 * sc.accuracy) + " %"));
      }
      md << "\n";
      for (auto& [name, clf] : clfs) {
        md << "![confusion " << name << "](confusion_" << name << "_" << sp.tag << ".png) ";
      }
      md << "\n\n";
      md << "Accuracy per object (" << sp.name << ", %):\n\n| Object | Windows |";
      for (auto& [name, clf] : clfs) md << " " << name << " |";
      md << "\n|---|---|";
      for (size_t ci = 0; ci < clfs.size(); ++ci) md << "---|";
      md << "\n";
      for (const auto& [object, e] : per_object) {
        md << "| " << object << " | " << e.first << " |";
        for (int right : e.second) md << " " << num("%.1f", 100.0 * right / std::max(1, e.first)) << " |";
        md << "\n";
      }
      md << "\n";
    }
    for (auto& [name, clf] : clfs) {
      const auto& s = clf->spec();
      if (!info(s, "n_in_sweep", "").empty()) md << "- " << s.arch << " N_in sweep (N_in:val acc): " << info(s, "n_in_sweep") << "\n";
    }

    // ---- Table 2 ----
    const int H = 5;
    for (const auto& sp : splits) {
      if (preds.empty()) break;
      std::vector<const dataset::Sample*> windows;
      for (const auto* s : data.of_split(sp.split))
        if (s->label == EventClass::TranslationalSlip || s->label == EventClass::RotationalSlip ||
            s->label == EventClass::Stable || s->label == EventClass::Noncontact)
          windows.push_back(s);
      windows = thin(windows, max_windows);
      if (windows.empty()) continue;
      const int stride = preds.front().second->spec().input.stride;
      const int n_in = preds.front().second->input_frames();
      // Data range for SSIM: of all true future frames of this split.
      float lo = 1e30f, hi = -1e30f;
      std::vector<std::vector<Field>> resampled;
      for (const auto* s : windows) {
        auto r = nn::resample_stream(s->frames, stride, n_in + H);
        if (static_cast<int>(r.size()) < n_in + H) throw InvalidInput("window too short for N_in + 5 frames");
        for (int k = n_in; k < n_in + H; ++k)
          for (size_t c = 0; c < r[static_cast<size_t>(k)].size(); ++c) {
            lo = std::min({lo, r[static_cast<size_t>(k)].dx[c], r[static_cast<size_t>(k)].dy[c]});
            hi = std::max({hi, r[static_cast<size_t>(k)].dx[c], r[static_cast<size_t>(k)].dy[c]});
          }
        resampled.push_back(std::move(r));
      }
      const double L = std::max(1e-6, static_cast<double>(hi - lo));
      md << "## Table 2: prediction, " << sp.name << " (" << windows.size()
         << " windows of translational slip, rotational slip, stable, noncontact; N_in " << n_in
         << ", stride " << stride << "; MSE in px^2; SSIM data range L = " << num("%.2f", L) << " px)\n\n"
         << "| Model | Metric | Frame 1 | Frame 2 | Frame 3 | Frame 4 | Frame 5 | T_f (ms) |\n|---|---|---|---|---|---|---|---|\n";
      struct Row {
        std::string name;
        std::vector<std::vector<double>> mse, ssim;
        double tf = 0;
      };
      std::vector<Row> rows;
      std::vector<std::vector<std::vector<Field>>> outputs;  // per model, per window (first `strips` only)
      // Three baselines after the models: the last frame copied, the last frame-to-frame step extrapolated
      // linearly (what a network must beat to have learnt more than a constant velocity), and the mean of the
      // last three frames held (how much of the copy's error is frame-to-frame noise that averaging removes).
      constexpr size_t kBaselines = 3;
      const auto baseline = [&](size_t b, const std::vector<Field>& r) {
        const Field& last = r[static_cast<size_t>(n_in - 1)];
        std::vector<Field> out(H, last);
        if (b == 0) return out;
        if (b == 2) {
          const int k0 = std::max(0, n_in - 3);
          const float w = 1.f / static_cast<float>(n_in - k0);
          Field mean = last;
          for (size_t c = 0; c < last.size(); ++c) {
            float sx = 0, sy = 0;
            for (int k = k0; k < n_in; ++k) {
              sx += r[static_cast<size_t>(k)].dx[c];
              sy += r[static_cast<size_t>(k)].dy[c];
            }
            mean.dx[c] = w * sx;
            mean.dy[c] = w * sy;
          }
          return std::vector<Field>(H, mean);
        }
        const Field& prev = r[static_cast<size_t>(n_in - 2)];
        for (int k = 0; k < H; ++k)
          for (size_t c = 0; c < last.size(); ++c) {
            out[static_cast<size_t>(k)].dx[c] = last.dx[c] + static_cast<float>(k + 1) * (last.dx[c] - prev.dx[c]);
            out[static_cast<size_t>(k)].dy[c] = last.dy[c] + static_cast<float>(k + 1) * (last.dy[c] - prev.dy[c]);
          }
        return out;
      };
      if (n_in < 2) throw InvalidInput("predictor N_in " + std::to_string(n_in) + " < 2: no step to extrapolate");
      for (size_t m = 0; m < preds.size() + kBaselines; ++m) {
        Row row;
        static const char* const kBaselineNames[kBaselines] = {"copy last frame", "linear extrapolation",
                                                               "mean of the last 3 frames"};
        row.name = m < preds.size() ? model_label(preds[m].first, preds[m].second->spec()) : kBaselineNames[m - preds.size()];
        row.mse.assign(H, {});
        row.ssim.assign(H, {});
        std::vector<std::vector<Field>> keep;
        ProgressBar bar(row.name + " " + sp.name, resampled.size());
        for (size_t i = 0; i < resampled.size(); ++i) {
          const auto& r = resampled[i];
          // Models read the sensor-rate window up to the newest history frame (a half_step network also reads
          // the frames between its model frames); the baselines the model-rate history.
          const auto& frames = windows[i]->frames;
          std::vector<Field> out =
              m < preds.size()
                  ? preds[m].second->predict_stream(std::span(frames).first(frames.size() - static_cast<size_t>(H * stride)), H)
                  : baseline(m - preds.size(), r);
          for (int k = 0; k < H; ++k) {
            row.mse[static_cast<size_t>(k)].push_back(eval::mse(r[static_cast<size_t>(n_in + k)], out[static_cast<size_t>(k)]));
            row.ssim[static_cast<size_t>(k)].push_back(eval::ssim(r[static_cast<size_t>(n_in + k)], out[static_cast<size_t>(k)], L));
          }
          if (static_cast<int>(i) < strips) keep.push_back(std::move(out));
          bar.tick();
        }
        bar.finish();
        if (m < preds.size()) {
          const auto& frames = windows.front()->frames;
          const auto stream = std::span(frames).first(frames.size() - static_cast<size_t>(H * stride));
          row.tf = median_ms(std::max(1, timing_runs / 4), [&] { (void)preds[m].second->predict_stream(stream, H); });
        }
        outputs.push_back(std::move(keep));
        rows.push_back(std::move(row));
      }
      for (const auto& row : rows) {
        md << "| " << row.name << " | MSE |";
        for (int k = 0; k < H; ++k) {
          const auto ms = eval::mean_std(row.mse[static_cast<size_t>(k)]);
          md << " " << num("%.4f", ms.mean) << " +- " << num("%.4f", ms.std) << " |";
        }
        md << " " << (row.tf > 0 ? num("%.2f", row.tf) : std::string("-")) << " |\n| | SSIM |";
        for (int k = 0; k < H; ++k) {
          const auto ms = eval::mean_std(row.ssim[static_cast<size_t>(k)]);
          md << " " << num("%.4f", ms.mean) << " +- " << num("%.4f", ms.std) << " |";
        }
        md << " |\n";
      }
      if (window_mse)
        for (const auto& row : rows)
          for (size_t i = 0; i < windows.size(); ++i) {
            *window_mse << row.name << "," << sp.tag << "," << event_name(windows[i]->label) << ","
                        << windows[i]->object << "," << windows[i]->seed;
            for (int k = 0; k < H; ++k) *window_mse << "," << num("%.6g", row.mse[static_cast<size_t>(k)][i]);
            for (int k = 0; k < H; ++k) *window_mse << "," << num("%.6g", row.ssim[static_cast<size_t>(k)][i]);
            *window_mse << "\n";
          }
      const EventClass predictor_classes[] = {EventClass::TranslationalSlip, EventClass::RotationalSlip,
                                              EventClass::Stable, EventClass::Noncontact};
      // Frame 1 by class: the MSE (where the error comes from) and the SSIM (which classes hold the mean down).
      for (const bool ssim_table : {false, true}) {
        md << "\nFrame-1 " << (ssim_table ? "SSIM" : "MSE") << " per class (" << sp.name
           << (ssim_table ? ")" : ", px^2; where the error comes from)") << ":\n\n| Model |";
        for (EventClass c : predictor_classes) md << " " << event_name(c) << " |";
        md << "\n|---|---|---|---|---|\n";
        for (const auto& row : rows) {
          md << "| " << row.name << " |";
          for (EventClass c : predictor_classes) {
            std::vector<double> v;
            for (size_t i = 0; i < windows.size(); ++i)
              if (windows[i]->label == c) v.push_back(ssim_table ? row.ssim[0][i] : row.mse[0][i]);
            md << " " << (v.empty() ? std::string("-") : num("%.4f", eval::mean_std(v).mean)) << " |";
          }
          md << "\n";
        }
      }
      md << "\n";
      for (const auto& [name, p] : preds) {
        const auto& s = p->spec();
        md << "- " << s.arch << ": end epoch " << info(s, "end_epoch") << " (best " << info(s, "best_epoch")
           << "), trained in " << info(s, "train_cpu_seconds") << " s CPU, " << info(s, "train_seconds")
           << " s wall\n";
      }
      md << "\n";
      // Strips: rows true / each model / the baselines, columns frames 1..5, HSV colouring (hue = direction,
      // value = magnitude, same scale in a strip).
      for (int i = 0; i < std::min<int>(strips, static_cast<int>(resampled.size())); ++i) {
        const auto& r = resampled[static_cast<size_t>(i)];
        float vmax = 0;
        for (int k = 0; k < H; ++k)
          for (size_t c = 0; c < r[0].size(); ++c)
            vmax = std::max(vmax, std::hypot(r[static_cast<size_t>(n_in + k)].dx[c], r[static_cast<size_t>(n_in + k)].dy[c]));
        // The label column is as wide as the widest row name (model files with long names stay readable).
        int left = 190;
        for (const auto& row : rows) {
          int base = 0;
          left = std::max(left, cv::getTextSize(row.name, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width + 15);
        }
        const int scale = 4, cw = 30 * scale + 6;
        const int nrows = static_cast<int>(rows.size()) + 1;
        const int top = 60;  // title, then a header per column (future frame and its time ahead)
        cv::Mat img(top + nrows * cw, left + H * cw, CV_8UC3, cv::Scalar(255, 255, 255));
        for (int k = 0; k < H; ++k)
          cv::putText(img, num("+%.0f", k + 1) + num(" (%.0f ms)", (k + 1) * 66.67),
                      {left + k * cw + 10, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
        cv::putText(img, std::string(event_name(windows[static_cast<size_t>(i)]->label)) + " / " +
                             windows[static_cast<size_t>(i)]->object + ", |d| max " + num("%.2f", vmax) + " px",
                    {5, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
        for (int row = 0; row < nrows; ++row) {
          const std::string label = row == 0 ? "true" : rows[static_cast<size_t>(row - 1)].name;
          cv::putText(img, label, {5, top + row * cw + cw / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
          for (int k = 0; k < H; ++k) {
            const Field& f = row == 0 ? r[static_cast<size_t>(n_in + k)]
                                      : outputs[static_cast<size_t>(row - 1)][static_cast<size_t>(i)][static_cast<size_t>(k)];
            hsv_field(f, vmax, scale).copyTo(img(cv::Rect(left + k * cw, top + row * cw, 30 * scale, 30 * scale)));
          }
        }
        const std::string file = "strip_" + sp.tag + "_" + std::to_string(i) + ".png";
        write_png(fs::path(out_dir) / file, img);
        md << "![strip](" << file << ") ";
      }
      md << "\n\n";
    }

    // ---- learning curves ----
    md << "## Learning curves\n\n";
    auto curves = [&](const std::string& name, const nn::ModelSpec& s) {
      const auto c = parse_history(info(s, "history", ""));
      std::string file = "curves_" + name + ".png";  // a file name without spaces or markup, for the link
      for (auto& ch : file)
        if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-') ch = '_';
      write_png(fs::path(out_dir) / file, curves_png(c, model_label(name, s), s.is_classifier()));
      md << "![curves " << name << "](" << file << ")\n";
    };
    for (auto& [name, c] : clfs) curves(name, c->spec());
    for (auto& [name, p] : preds)
      if (!mirror_variants.count(name)) curves(name, p->spec());
    md << "\n## Models\n\n";
    for (auto& [name, c] : clfs)
      md << "- `" << name << "`: " << c->spec().arch << ", command: `" << info(c->spec(), "command") << "`\n";
    for (auto& [name, p] : preds)
      md << "- `" << name << "`: " << p->spec().arch << ", command: `" << info(p->spec(), "command") << "`\n";
    std::ofstream out(fs::path(out_dir) / "report.md");
    out << md.str();
    if (!out) throw IoError("cannot write " + (fs::path(out_dir) / "report.md").string());
    spdlog::info("wrote {}", (fs::path(out_dir) / "report.md").string());
    return 0;
  } catch (const InvalidInput& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
