#pragma once
// Metrics of tactile-eval: classification scores from a confusion matrix, and the frame metrics of the
// paper's Table 2 (MSE, SSIM) on displacement fields.
#include <array>
#include <cstddef>  // before tactile/core/field.hpp, which uses size_t without including it
#include <vector>

#include "tactile/core/field.hpp"

namespace tactile::eval {

/// confusion[t][p]: windows of true class t predicted as p.
struct Scores {
  double accuracy = 0;
  double macro_precision = 0;  ///< mean over classes that occur in the truth
  double macro_recall = 0;
  double macro_f1 = 0;
  int windows = 0;
};
Scores scores(const std::vector<std::vector<int>>& confusion);

/// Mean squared difference over both channels and all cells, px^2.
double mse(const Field& a, const Field& b);

/// SSIM (Wang et al. 2004) of b against the reference a, per channel with a 7x7 uniform window over the
/// valid region (no padding), C1 = (0.01 L)^2, C2 = (0.03 L)^2, averaged over the two channels. L is the
/// data range, fixed for a whole evaluation (docs/training.md says how tactile-eval picks it).
double ssim(const Field& a, const Field& b, double data_range);

struct MeanStd {
  double mean = 0, std = 0;
};
MeanStd mean_std(const std::vector<double>& v);

}  // namespace tactile::eval
