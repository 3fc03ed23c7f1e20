#pragma once
// Training with the paper's protocol (docs/training.md): batch 16, Adam, initial learning rate 4e-5
// (classifiers) / 6e-5 (predictors) decreasing per epoch, weight decay 0.05, early stopping on the validation
// split, deterministic from a seed, checkpoints after every epoch and resume from them.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tactile/dataset/dataset.hpp"
#include "tactile/nn/model_file.hpp"

namespace tactile::train {

/// The classes the predictors are trained on (the paper leaves out rolling, making and breaking contact).
bool predictor_class(EventClass c);

struct TrainConfig {
  std::string arch = "lstm";
  int n_in = 0;            ///< 0: the architecture's default (12 classifiers, 10 predictors)
  int stride = 2;          ///< resampling of the 30 Hz windows
  int horizons = 5;        ///< predictors: future frames in the loss
  int batch = 16;
  double lr = 0;           ///< 0: 4e-5 classifiers, 6e-5 predictors
  double lr_decay = 0.95;  ///< learning rate multiplied by this after every epoch
  double weight_decay = 0.05;
  /// "adam": torch Adam, weight decay as an L2 term in the gradient (PyTorch's Adam, as the paper);
  /// "adamw": decoupled weight decay (Loshchilov & Hutter), which stays sane at larger learning rates.
  std::string optimizer = "adam";
  int max_epochs = 60;
  int patience = 6;        ///< early stopping: epochs without a better validation loss
  /// Wall-clock budget (0: none): no epoch is started that would, at the last epoch's length, end past it; a
  /// run always trains at least one epoch.
  double time_budget_s = 0;
  int max_train = 0;       ///< use at most this many training windows (0: all); a seeded choice
  /// Augmentation: each training window is mirrored left-right and/or top-bottom with probability 1/2 each
  /// (columns reversed and dX negated; rows reversed and dY negated). Every class maps onto itself under a
  /// mirror (a slip stays a slip, a rotation turns the other way), so this is 4x the data for free.
  bool mirror = false;
  /// Augmentation: each training window is drawn at random from one of the `stride` resampling phases: phase p
  /// drops the episode's newest p frames (30 Hz) before resampling, so at stride 2 an episode gives two distinct
  /// windows, the second ending 33 ms earlier. Validation keeps the paper's phase (newest frame kept). Needs
  /// stride - 1 more frames per episode than the windows read.
  bool phases = false;
  /// Predictors: the training loss is the MSE of the `horizons` future frames only (the validation metric),
  /// not of every frame (the teacher-forced one-step predictions inside the history dominate that loss 9:5 and
  /// can improve while the fed-back rollout gets worse).
  bool future_loss = false;
  /// Predictors with future_loss: horizon k's squared error is weighted k^-p, the weights scaled to mean 1
  /// (0: every horizon alike). The validation metric stays the unweighted future MSE.
  double horizon_weight_power = 0;
  /// Weight averaging (0: off): after every optimiser step an exponential moving average of the weights is
  /// updated, avg = d * avg + (1 - d) * w with d = min(ema, (1 + steps) / (10 + steps)) (the warm-up keeps the
  /// random initialisation from lingering). Validation, early stopping and the exported model use the average;
  /// training continues from the raw weights. In [0, 1).
  double ema = 0;
  uint64_t seed = 1;
  int threads = 1;         ///< torch intra-op threads (docs/training.md has the measurements)
  std::map<std::string, int64_t> hyper;  ///< overrides of the default sizes
  std::filesystem::path checkpoint_dir;  ///< empty: no checkpoints
  bool resume = false;     ///< continue from checkpoint_dir if it holds a checkpoint
  bool progress = true;
};

struct EpochStats {
  int epoch = 0;
  double train_loss = 0, train_acc = 0;  // acc: classifiers only
  double val_loss = 0, val_acc = 0;
  double lr = 0;
  double seconds = 0;      ///< wall time of the epoch (training + validation)
  double cpu_seconds = 0;  ///< CPU time of the process during the epoch (the honest cost on a shared machine)
};

struct TrainResult {
  nn::ModelFile model;  ///< weights of the best validation epoch, with info filled in
  std::vector<EpochStats> history;
  int best_epoch = 0;
  int end_epoch = 0;
  double seconds = 0;
};

/// Model switches that change inference only, not what the weights were trained to compute: training ignores
/// them (the net trains and validates without them), the exported model carries them.
inline constexpr std::array<const char*, 1> kInferenceSwitches = {"mirror_average"};

/// The model with inference switches set (0 or 1; tactile-train --reexport). InvalidInput for any other key, or
/// a value other than 0 / 1.
nn::ModelFile with_inference_switches(nn::ModelFile model, const std::map<std::string, int64_t>& switches);

/// Trains one network on the dataset's Train split, validating on its Validation split. Throws
/// InvalidInput if a split is empty or the configuration is inconsistent.
TrainResult train(const dataset::Dataset& data, const TrainConfig& config);

/// The stride-resampled windows of one split as a tensor-ready float buffer [N, T, 2, rows, cols] (raw
/// pixels, not normalised) and labels; T = frames counted back from the newest resampled frame. drop_newest > 0:
/// resampled after dropping the episode's newest drop_newest frames (another stride phase, TrainConfig::phases).
struct Windows {
  std::vector<float> x;
  std::vector<int64_t> y;
  int64_t n = 0, t = 0, rows = 0, cols = 0;
};
Windows make_windows(const std::vector<const dataset::Sample*>& samples, int stride, int frames, int drop_newest = 0);

/// The learning history as text, one line per epoch "epoch,train_loss,train_acc,val_loss,val_acc,lr,seconds,cpu_seconds"
/// (stored in the model's info["history"]; tactile-eval plots it).
std::string history_csv(const std::vector<EpochStats>& history);

/// The time-budget rule: after an epoch that ended `elapsed_s` into the run and took `last_epoch_s`, another
/// one is started only if it would end within `budget_s` (0: no budget) at the same length.
bool another_epoch_fits(double elapsed_s, double last_epoch_s, double budget_s);

}  // namespace tactile::train
