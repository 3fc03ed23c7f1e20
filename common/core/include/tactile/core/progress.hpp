#pragma once
// A progress bar for long work (dataset generation, training, replay), drawn on stderr.
// On a terminal it redraws one line; otherwise (CI logs, pipes) it prints a line every 10 %.
#include <cstdint>
#include <string>

namespace tactile {

class ProgressBar {
 public:
  /// total: number of steps; label: shown before the bar.
  ProgressBar(std::string label, uint64_t total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Advance by n steps; suffix (e.g. "loss 0.31 acc 92.1%") is shown after the bar.
  void tick(uint64_t n = 1, const std::string& suffix = {});
  void set(uint64_t done, const std::string& suffix = {});
  /// Print the final line (also done by the destructor).
  void finish(const std::string& suffix = {});

 private:
  void draw(bool final);
  std::string label_;
  uint64_t total_;
  uint64_t done_ = 0;
  std::string suffix_;
  int64_t start_ns_;
  int64_t last_draw_ns_ = 0;
  int last_decile_ = -1;
  bool tty_;
  bool finished_ = false;
};

}  // namespace tactile
