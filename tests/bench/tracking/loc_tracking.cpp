// Localisation experiment (run by hand: bin/loc_tracking [320|640] [episodes per class]): sub-pixel
// estimators compared on the simulator's frames, per visible marker, started from the truth plus a random
// offset (as a tracker's prediction would be), tracking logic left out. Prints median / p90 error per
// estimator, for all visible markers and for markers with no clutter touching them.
#include <Eigen/Dense>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tactile/sim/episode.hpp"
#include "tactile/tracking/detector.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
struct FitOpts {
  bool fit_radius = true;
  bool fit_blur = false;
  bool contrast_plane = true;  // darkening a0 + a1 u + a2 v (the ink darkens a brighter scene more)
  bool quadratic_bg = false;
  bool robust = false;
  bool mean_sigma = false;
  float window = 1.7f;  // window radius in marker radii (plus blur)
  int iterations = 4;
};

// Gauss-Newton fit of I = B(x) - A(x) m(|x - p|; r, s) around start. Returns false if it fails.
bool fit_disc(const cv::Mat& g, cv::Point2f start, float r0, float s0, const FitOpts& o, cv::Point2f& out,
              float* r_out = nullptr) {
  const int cx = static_cast<int>(std::lround(start.x)), cy = static_cast<int>(std::lround(start.y));
  const float R = o.window * r0 + 2.f * s0;
  const int h = static_cast<int>(std::ceil(R));
  if (cx - h < 0 || cy - h < 0 || cx + h >= g.cols || cy + h >= g.rows) return false;
  // Parameters: px, py, r, s, b0 b1 b2 [b3 b4 b5], a0 [a1 a2].
  std::vector<int> idx;
  double px = start.x, py = start.y, r = r0, s = s0;
  const int nb = o.quadratic_bg ? 6 : 3;
  const int na = o.contrast_plane ? 3 : 1;
  const int np = 2 + (o.fit_radius ? 1 : 0) + (o.fit_blur ? 1 : 0) + nb + na;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nb), a = Eigen::VectorXd::Zero(na);
  // Initial linear parameters: background = mean of the outer ring, a0 = that minus the centre.
  {
    double sum = 0;
    int n = 0;
    for (int y = -h; y <= h; ++y)
      for (int x = -h; x <= h; ++x) {
        const float d = std::hypot(static_cast<float>(x), static_cast<float>(y));
        if (d > R || d < R - 1.5f) continue;
        sum += g.at<uint8_t>(cy + y, cx + x);
        ++n;
      }
    b(0) = n ? sum / n : 128;
    a(0) = b(0) - g.at<uint8_t>(cy, cx);
  }
  std::vector<double> w_rob;
  double sigma = 1e9;
  for (int it = 0; it < o.iterations; ++it) {
    Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(np, np);
    Eigen::VectorXd jtr = Eigen::VectorXd::Zero(np);
    Eigen::VectorXd jrow(np);
    std::vector<double> res_abs;
    for (int y = -h; y <= h; ++y) {
      for (int x = -h; x <= h; ++x) {
        const double u = x, v = y;
        if (std::hypot(u, v) > R) continue;
        const double ex = cx + x - px, ey = cy + y - py;
        const double d = std::max(1e-6, std::hypot(ex, ey));
        const double z = (d - r) / s;
        const double m = 0.5 * std::erfc(z / std::sqrt(2.0));
        const double phi = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
        const double dm_dd = -phi / s, dm_dr = phi / s, dm_ds = phi * z / s;
        double B = b(0) + b(1) * u + b(2) * v;
        if (o.quadratic_bg) B += b(3) * u * u + b(4) * u * v + b(5) * v * v;
        double A = a(0);
        if (o.contrast_plane) A += a(1) * u + a(2) * v;
        const double model = B - A * m;
        const double I = g.at<uint8_t>(cy + y, cx + x);
        const double res = I - model;
        res_abs.push_back(std::abs(res));
        double w = 1;
        if (o.robust && it > 0) {
          const double k = 2.0 * sigma;
          if (std::abs(res) > k) w = k / std::abs(res);
        }
        int c = 0;
        jrow(c++) = -A * dm_dd * (-ex / d);
        jrow(c++) = -A * dm_dd * (-ey / d);
        if (o.fit_radius) jrow(c++) = -A * dm_dr;
        if (o.fit_blur) jrow(c++) = -A * dm_ds;
        jrow(c++) = 1;
        jrow(c++) = u;
        jrow(c++) = v;
        if (o.quadratic_bg) {
          jrow(c++) = u * u;
          jrow(c++) = u * v;
          jrow(c++) = v * v;
        }
        jrow(c++) = -m;
        if (o.contrast_plane) {
          jrow(c++) = -m * u;
          jrow(c++) = -m * v;
        }
        jtj.noalias() += w * jrow * jrow.transpose();
        jtr.noalias() += w * res * jrow;
      }
    }
    if (o.robust && o.mean_sigma) {
      double sum = 0;
      for (double q : res_abs) sum += q;
      sigma = std::max(1.0, 1.25 * sum / static_cast<double>(res_abs.size()));
    } else if (o.robust) {
      std::nth_element(res_abs.begin(), res_abs.begin() + static_cast<long>(res_abs.size() / 2), res_abs.end());
      sigma = std::max(1.0, 1.4826 * res_abs[res_abs.size() / 2]);
    }
    jtj.diagonal() *= 1.0 + 1e-6;
    const Eigen::VectorXd delta = jtj.ldlt().solve(jtr);
    if (!delta.allFinite()) return false;
    int c = 0;
    px += std::clamp(delta(c++), -1.0, 1.0);
    py += std::clamp(delta(c++), -1.0, 1.0);
    if (o.fit_radius) r = std::clamp(r + delta(c++), 0.6 * r0, 1.5 * r0);
    if (o.fit_blur) s = std::clamp(s + delta(c++), 0.3, 3.0 * s0);
    for (int k = 0; k < nb; ++k) b(k) += delta(c++);
    for (int k = 0; k < na; ++k) a(k) += delta(c++);
  }
  if (std::hypot(px - start.x, py - start.y) > r0) return false;
  out = {static_cast<float>(px), static_cast<float>(py)};
  if (r_out) *r_out = static_cast<float>(r);
  return true;
}

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Acc {
  std::string name;
  std::vector<float> all, clean, textured;
  long fail = 0;
  double seconds = 0;
  static double med(std::vector<float> v, double q) {
    if (v.empty()) return NAN;
    const auto k = static_cast<long>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<size_t>(k)];
  }
};
}  // namespace

int main(int argc, char** argv) {
  const int width = argc > 1 ? std::atoi(argv[1]) : 320;
  const int per_class = argc > 2 ? std::atoi(argv[2]) : 1;
  const int stride = argc > 3 ? std::atoi(argv[3]) : 3;
  sim::SimConfig cfg;
  cfg.sensor = width == 640 ? sim::SensorModel::fv640() : sim::SensorModel::fv320();
  cfg.render.encoding = sim::Encoding::Mono8;
  if (const char* v = std::getenv("DIAG_RENDER")) {
    const std::string rr = v;
    if (rr == "clean") cfg.render = sim::RenderOptions::clean();
    if (rr == "flat") cfg.render.cluttered_background = false;
    cfg.render.encoding = sim::Encoding::Mono8;
  }
  sim::EpisodeGenerator gen(cfg);
  DetectorOptions no;
  no.subpixel_fit = false;
  no.radial_edges = false;  // the correlation peak alone
  MarkerDetector ncc(no);
  DetectorOptions po = no;
  po.polish = true;
  MarkerDetector polish(po);
  DetectorOptions fo;
  fo.radial_edges = false;
  MarkerDetector fitted(fo);  // NCC peak + disc fit
  MarkerDetector full;        // the defaults: NCC peak + disc fit + radial edges
  const auto r0 = static_cast<float>(cfg.sensor.marker_radius_px);
  const float scale = static_cast<float>(cfg.sensor.width) / 640.f;
  const float s0 = std::sqrt(std::pow(0.9f * scale, 2.f) + 1.f / 12.f);
  std::vector<std::pair<std::string, FitOpts>> fits;
  auto add = [&](std::string n, FitOpts f) { fits.emplace_back(std::move(n), f); };
  FitOpts base;
  base.fit_radius = true;
  base.contrast_plane = true;
  base.robust = true;
  base.mean_sigma = true;
  base.window = 1.1f;
  base.iterations = 3;
  add("reference gn (double, erfc)", base);
  std::vector<Acc> acc(3 + fits.size());
  // The radial edges' variants (exterior band, weights, rays, steps, rounds) were compared here with a copy of the
  // algorithm (docs/tracking.md; the code at cb77faf); the detector's own is measured now.
  const size_t full0 = 3 + fits.size();
  acc.resize(full0 + 1);
  acc[full0].name = "detector default (+ radial edges)";
  acc[0].name = "ncc peak";
  acc[1].name = "ncc + centroid polish";
  acc[2].name = "ncc + disc fit";
  for (size_t k = 0; k < fits.size(); ++k) acc[3 + k].name = fits[k].first;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> off(-0.8f, 0.8f);
  long n = 0;
  for (int k = 0; k < per_class; ++k) {
    for (int c = 0; c < kNumEventClasses; ++c) {
      const auto ep = gen.generate(static_cast<EventClass>(c), 1000 * static_cast<uint64_t>(c) + static_cast<uint64_t>(k) + 1);
      for (size_t fr = 0; fr < ep.images.size(); fr += static_cast<size_t>(stride)) {
        const auto& t = ep.truth[fr];
        const cv::Mat& img = ep.images[fr];
        for (size_t m = 0; m < t.marker_px.size(); ++m) {
          if (!t.marker_visible[m]) continue;
          const cv::Point2f truth = t.marker_px[m];
          const cv::Point2f start = truth + cv::Point2f(off(rng), off(rng));
          const bool clean = t.marker_surround_dark[m] <= 0.f && t.marker_seen_fraction[m] >= 0.99f;
          auto score = [&](Acc& a, bool ok, cv::Point2f p) {
            if (!ok) {
              ++a.fail;
              return;
            }
            const float e = std::hypot(p.x - truth.x, p.y - truth.y);
            a.all.push_back(e);
            if (clean) a.clean.push_back(e);
            if (t.marker_surround_dark[m] > 0.f) a.textured.push_back(e);
          };
          double t0 = cpu_now();
          auto d = ncc.refine(img, start, 2.f, r0);
          acc[0].seconds += (cpu_now() - t0);
          score(acc[0], d.has_value(), d ? d->position : cv::Point2f());
          auto d2 = polish.refine(img, start, 2.f, r0);
          score(acc[1], d2.has_value(), d2 ? d2->position : cv::Point2f());
          t0 = cpu_now();
          auto d3 = fitted.refine(img, start, 2.f, r0);
          acc[2].seconds += (cpu_now() - t0);
          score(acc[2], d3.has_value(), d3 ? d3->position : cv::Point2f());
          if (!d) {
            for (size_t q = 3; q < acc.size(); ++q) ++acc[q].fail;
            continue;
          }
          {
            t0 = cpu_now();
            auto d4 = full.refine(img, start, 2.f, r0);
            acc[full0].seconds += (cpu_now() - t0);
            score(acc[full0], d4.has_value(), d4 ? d4->position : cv::Point2f());
          }
          ++n;
          for (size_t q = 0; q < fits.size(); ++q) {
            cv::Point2f p;
            t0 = cpu_now();
            const bool ok = fit_disc(img, d->position, r0, s0, fits[q].second, p);
            acc[3 + q].seconds += (cpu_now() - t0);
            score(acc[3 + q], ok, p);
          }
        }
      }
    }
  }
  {
    // Timing: refine from the NCC peak itself (as in tracking with a good prediction), fit off and on.
    const auto ep = gen.generate(EventClass::TranslationalSlip, 5);
    const cv::Mat& img = ep.images[20];
    std::vector<cv::Point2f> starts;
    for (size_t m = 0; m < ep.truth[20].marker_px.size(); ++m) {
      if (!ep.truth[20].marker_visible[m]) continue;
      if (auto d = ncc.refine(img, ep.truth[20].marker_px[m], 2.f, r0)) starts.push_back(d->position);
    }
    for (const MarkerDetector* det : {&ncc, &fitted}) {
      const double t0 = cpu_now();
      long calls = 0;
      for (int rep = 0; rep < 200; ++rep) {
        for (const auto& p : starts) {
          auto d = det->refine(img, p, 2.f, r0);
          calls += d.has_value();
        }
      }
      std::printf("timing %s: %.3f us per refine (%zu markers)\n", det == &ncc ? "ncc only" : "ncc + fit",
                  1e6 * (cpu_now() - t0) / (200.0 * static_cast<double>(starts.size())), starts.size());
    }
    if (std::getenv("LOC_TIMING_ONLY")) return 0;
  }
  std::printf("%dx%d, %d episodes per class, every %d-th frame, %ld markers; r0 %.2f s0 %.2f\n", cfg.sensor.width,
              cfg.sensor.height, per_class, stride, n, r0, s0);
  for (auto& a : acc)
    std::printf("  %-36s all: median %.4f p90 %.4f p99 %.3f  clean: median %.4f p90 %.4f  clutter-touched (%zu): median %.3f p90 %.3f p99 %.3f  fail %ld  %.2f us\n", a.name.c_str(),
                Acc::med(a.all, 0.5), Acc::med(a.all, 0.9), Acc::med(a.all, 0.99), Acc::med(a.clean, 0.5), Acc::med(a.clean, 0.9),
                a.textured.size(), Acc::med(a.textured, 0.5), Acc::med(a.textured, 0.9), Acc::med(a.textured, 0.99), a.fail,
                1e6 * a.seconds / std::max<size_t>(1, a.all.size()));
  return 0;
}
