#include "tactile/eval/metrics.hpp"

#include <cmath>

#include "tactile/core/error.hpp"

namespace tactile::eval {

Scores scores(const std::vector<std::vector<int>>& cm) {
  Scores s;
  const size_t n = cm.size();
  long total = 0, correct = 0;
  int present = 0;
  for (size_t t = 0; t < n; ++t) {
    if (cm[t].size() != n) throw InvalidInput("confusion matrix is not square");
    long support = 0, predicted = 0;
    for (size_t p = 0; p < n; ++p) {
      support += cm[t][p];
      predicted += cm[p][t];
      total += cm[t][p];
    }
    correct += cm[t][t];
    if (support == 0) continue;
    ++present;
    const double prec = predicted > 0 ? static_cast<double>(cm[t][t]) / static_cast<double>(predicted) : 0.0;
    const double rec = static_cast<double>(cm[t][t]) / static_cast<double>(support);
    s.macro_precision += prec;
    s.macro_recall += rec;
    s.macro_f1 += prec + rec > 0 ? 2 * prec * rec / (prec + rec) : 0.0;
  }
  if (present > 0) {
    s.macro_precision /= present;
    s.macro_recall /= present;
    s.macro_f1 /= present;
  }
  s.windows = static_cast<int>(total);
  s.accuracy = total > 0 ? static_cast<double>(correct) / static_cast<double>(total) : 0.0;
  return s;
}

double mse(const Field& a, const Field& b) {
  if (a.size() != b.size() || a.dx.size() != b.dx.size())
    throw InvalidInput("mse: fields of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + " cells");
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double ex = a.dx[k] - b.dx[k], ey = a.dy[k] - b.dy[k];
    s += ex * ex + ey * ey;
  }
  return s / (2.0 * static_cast<double>(a.size()));
}

double ssim(const Field& a, const Field& b, double L) {
  if (a.rows != b.rows || a.cols != b.cols) throw InvalidInput("ssim: fields of different sizes");
  constexpr int kWin = 7;
  if (a.rows < kWin || a.cols < kWin) throw InvalidInput("ssim: fields smaller than the 7x7 window");
  const double c1 = (0.01 * L) * (0.01 * L), c2 = (0.03 * L) * (0.03 * L);
  double total = 0;
  for (int ch = 0; ch < 2; ++ch) {
    const auto& x = ch == 0 ? a.dx : a.dy;
    const auto& y = ch == 0 ? b.dx : b.dy;
    double sum = 0;
    int n = 0;
    for (int r = 0; r + kWin <= a.rows; ++r)
      for (int c = 0; c + kWin <= a.cols; ++c) {
        double mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
        for (int i = 0; i < kWin; ++i)
          for (int j = 0; j < kWin; ++j) {
            const size_t k = static_cast<size_t>(r + i) * a.cols + c + j;
            mx += x[k];
            my += y[k];
            xx += double{x[k]} * x[k];
            yy += double{y[k]} * y[k];
            xy += double{x[k]} * y[k];
          }
        constexpr double np = kWin * kWin;
        mx /= np;
        my /= np;
        // Sample (co)variances, as scikit-image's default.
        const double vx = (xx - np * mx * mx) / (np - 1), vy = (yy - np * my * my) / (np - 1);
        const double cxy = (xy - np * mx * my) / (np - 1);
        sum += ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
        ++n;
      }
    total += sum / n;
  }
  return total / 2.0;
}

MeanStd mean_std(const std::vector<double>& v) {
  MeanStd r;
  if (v.empty()) return r;
  for (double x : v) r.mean += x;
  r.mean /= static_cast<double>(v.size());
  for (double x : v) r.std += (x - r.mean) * (x - r.mean);
  r.std = std::sqrt(r.std / static_cast<double>(v.size()));
  return r;
}

}  // namespace tactile::eval
