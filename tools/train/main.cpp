// tactile train: trains one of the paper's networks on a tactile dataset and writes a tactile::nn model file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/train/trainer.hpp"

int main(int argc, char** argv) {
  using namespace tactile;
  CLI::App app{"Train a contact-event classifier or a tactile frame predictor (libtorch, CPU) and export it to "
               "the tactile::nn model format used by the services. Protocol and sizes: docs/training.md."};
  train::TrainConfig cfg;
  std::string data_path, out_path, sweep, command;
  std::vector<std::string> hyper;
  bool quiet = false;
  std::string reexport;
  auto* arch_opt =
      app.add_option("--arch", cfg.arch, "lstm | convlstm | cnn_lstm | pixelmotionnet | prednet | convlstm_predictor");
  auto* data_opt =
      app.add_option("--dataset,-d", data_path, "dataset file (tactile dataset format, docs/dataset-format.md)");
  app.add_option("--reexport", reexport,
                 "no training: copy this trained model to --out with the inference switches given by --hyper "
                 "(mirror_average=0|1); the weights stay as they are");
  app.add_option("--out,-o", out_path, "model file to write (e.g. models/lstm.tnn)")->required();
  app.add_option("--n-in", cfg.n_in, "input frames N_in at the model rate (default 12 classifiers, 10 predictors)");
  app.add_option("--n-in-sweep", sweep, "comma-separated N_in values: trains one model per value, keeps the best");
  app.add_option("--stride", cfg.stride, "resampling stride of the 30 Hz windows")->capture_default_str();
  app.add_option("--horizons", cfg.horizons, "predictors: future frames in the loss")->capture_default_str();
  app.add_option("--batch", cfg.batch, "batch size")->capture_default_str();
  app.add_option("--lr", cfg.lr, "initial learning rate (default 4e-5 classifiers, 6e-5 predictors)");
  app.add_option("--lr-decay", cfg.lr_decay, "learning rate factor per epoch")->capture_default_str();
  app.add_option("--optimizer", cfg.optimizer, "adam (L2 in the gradient, the paper's) or adamw (decoupled)")
      ->capture_default_str();
  app.add_option("--weight-decay", cfg.weight_decay, "Adam weight decay")->capture_default_str();
  app.add_option("--epochs", cfg.max_epochs, "maximum epochs")->capture_default_str();
  app.add_option("--patience", cfg.patience, "early stopping: epochs without a better validation loss")
      ->capture_default_str();
  app.add_option("--time-budget", cfg.time_budget_s, "wall-clock seconds: start no epoch that would end past them at the last epoch's length (0: none)");
  app.add_option("--max-train", cfg.max_train, "use at most this many training windows (0: all)");
  app.add_flag("--future-loss", cfg.future_loss, "predictors: train on the MSE of the future frames only");
  app.add_option("--horizon-weight-power", cfg.horizon_weight_power,
                 "predictors with --future-loss: weight horizon k's error by k^-P, mean 1 (0: all alike)")
      ->capture_default_str();
  app.add_option("--ema", cfg.ema,
                 "validate and export an exponential moving average of the weights with this decay per step, e.g. "
                 "0.999 (0: the weights themselves)")
      ->capture_default_str();
  app.add_flag("--mirror", cfg.mirror, "augment: mirror training windows left-right / top-bottom at random");
  app.add_flag("--phases", cfg.phases,
               "augment: draw each training window from a random stride phase (phase p drops the newest p frames)");
  app.add_option("--seed", cfg.seed, "seed of initialisation, shuffling and dropout")->capture_default_str();
  app.add_option("--threads", cfg.threads, "torch threads (1 was fastest here, docs/training.md)")
      ->capture_default_str();
  app.add_option("--hyper", hyper, "size override key=value (e.g. hidden=256), repeatable");
  app.add_option("--checkpoint", cfg.checkpoint_dir, "folder for per-epoch checkpoints");
  app.add_flag("--resume", cfg.resume, "continue from --checkpoint if it holds a checkpoint");
  app.add_flag("--quiet,-q", quiet, "no progress bars");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  log::init("tactile-train");
  cfg.progress = !quiet;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  try {
    for (const auto& h : hyper) {
      const auto eq = h.find('=');
      if (eq == std::string::npos) throw InvalidInput("--hyper '" + h + "' is not key=value");
      try {
        cfg.hyper[h.substr(0, eq)] = std::stoll(h.substr(eq + 1));
      } catch (const std::logic_error&) {
        throw InvalidInput("--hyper '" + h + "': '" + h.substr(eq + 1) + "' is not an integer");
      }
    }
    if (!reexport.empty()) {
      if (*arch_opt || *data_opt) throw InvalidInput("--reexport copies a trained model: no --arch or --dataset");
      auto model = train::with_inference_switches(nn::read_model_file(reexport), cfg.hyper);
      model.spec.info["reexported_by"] = command;
      nn::write_model_file(out_path, model);
      std::string changes;
      for (const auto& h : hyper) changes += (changes.empty() ? "" : ", ") + h;
      spdlog::info("wrote {} ({} with {})", out_path, reexport, changes.empty() ? "no change" : changes);
      return 0;
    }
    if (!*arch_opt || !*data_opt) throw InvalidInput("--arch and --dataset are required (or --reexport MODEL)");
    std::vector<int> n_ins;
    if (!sweep.empty()) {
      std::stringstream ss(sweep);
      for (std::string tok; std::getline(ss, tok, ',');) n_ins.push_back(std::stoi(tok));
    } else {
      n_ins.push_back(cfg.n_in);
    }
    spdlog::info("reading {}", data_path);
    const auto data = dataset::read_dataset(data_path);
    spdlog::info("{} windows", data.samples.size());
    std::optional<train::TrainResult> best;
    std::string sweep_info;
    for (int n : n_ins) {
      train::TrainConfig c = cfg;
      c.n_in = n;
      if (n_ins.size() > 1 && !cfg.checkpoint_dir.empty()) c.checkpoint_dir = cfg.checkpoint_dir / ("n_in_" + std::to_string(n));
      auto r = train::train(data, c);
      const bool clf = r.model.spec.is_classifier();
      const double score = clf ? -std::stod(r.model.spec.info.at("best_val_acc")) : std::stod(r.model.spec.info.at("best_val_loss"));
      spdlog::info("{} N_in {}: best epoch {} of {}, val loss {} acc {}, {:.0f} s", c.arch, r.model.spec.input.n_in,
                   r.best_epoch, r.end_epoch, r.model.spec.info.at("best_val_loss"),
                   r.model.spec.info.count("best_val_acc") ? r.model.spec.info.at("best_val_acc") : "-", r.seconds);
      sweep_info += (sweep_info.empty() ? "" : ",") + std::to_string(r.model.spec.input.n_in) + ":" +
                    (clf ? r.model.spec.info.at("best_val_acc") : r.model.spec.info.at("best_val_loss"));
      if (!best || score < (best->model.spec.is_classifier() ? -std::stod(best->model.spec.info.at("best_val_acc"))
                                                              : std::stod(best->model.spec.info.at("best_val_loss"))))
        best = std::move(r);
    }
    best->model.spec.info["command"] = command;
    best->model.spec.info["dataset"] = data_path;
    best->model.spec.info["n_in_sweep"] = sweep_info;
    for (const auto& [k, v] : data.metadata) best->model.spec.info["dataset." + k] = v;
    nn::write_model_file(out_path, best->model);
    spdlog::info("wrote {} (N_in {}, trained {} s)", out_path, best->model.spec.input.n_in,
                 best->model.spec.info.at("train_seconds"));
    return 0;
  } catch (const InvalidInput& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
