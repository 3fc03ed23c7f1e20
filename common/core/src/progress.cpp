#include "tactile/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "tactile/core/time.hpp"

namespace tactile {

ProgressBar::ProgressBar(std::string label, uint64_t total)
    : label_(std::move(label)), total_(std::max<uint64_t>(total, 1)), start_ns_(monotonic_ns()),
      tty_(isatty(STDERR_FILENO) != 0) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::tick(uint64_t n, const std::string& suffix) { set(done_ + n, suffix); }

void ProgressBar::set(uint64_t done, const std::string& suffix) {
  done_ = std::min(done, total_);
  if (!suffix.empty()) suffix_ = suffix;
  draw(false);
}

void ProgressBar::finish(const std::string& suffix) {
  if (finished_) return;
  if (!suffix.empty()) suffix_ = suffix;
  draw(true);
  finished_ = true;
}

void ProgressBar::draw(bool final) {
  const int64_t now = monotonic_ns();
  const double frac = static_cast<double>(done_) / static_cast<double>(total_);
  const int decile = static_cast<int>(frac * 10.0);
  if (!final) {
    if (tty_ && now - last_draw_ns_ < 100'000'000) return;  // redraw at most 10 times a second
    if (!tty_ && decile == last_decile_) return;
  }
  last_draw_ns_ = now;
  last_decile_ = decile;
  const double elapsed = static_cast<double>(now - start_ns_) * 1e-9;
  const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %3.0f%% %llu/%llu %.1fs%s%s%s", tty_ ? "\r\033[K" : "", label_.c_str(),
               bar.c_str(), frac * 100.0, static_cast<unsigned long long>(done_),
               static_cast<unsigned long long>(total_), elapsed,
               final ? "" : (" eta " + std::to_string(static_cast<int>(eta)) + "s").c_str(),
               suffix_.empty() ? "" : ("  " + suffix_).c_str(), (tty_ && !final) ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace tactile
