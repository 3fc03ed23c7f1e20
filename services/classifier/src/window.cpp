#include "tactile/inference/window.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "tactile/core/error.hpp"

namespace tactile::inference {

namespace {

// Stamps are arbitrary int64 here (a pure library), so differences saturate instead of overflowing.
int64_t sat_sub(int64_t a, int64_t b) {
  int64_t r = 0;
  if (__builtin_sub_overflow(a, b, &r)) return a > b ? std::numeric_limits<int64_t>::max() : std::numeric_limits<int64_t>::min();
  return r;
}

std::string seconds(int64_t ns) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(ns) * 1e-9);
  return buf;
}

std::string stamp_text(int64_t ns) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6f", static_cast<double>(ns) * 1e-9);
  return buf;
}

bool all_finite(const std::vector<float>& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

}  // namespace

void WindowConfig::validate() const {
  auto bad = [](const std::string& what) { throw InvalidInput("window: " + what); };
  if (!(source_rate_hz >= 0.1) || !std::isfinite(source_rate_hz) || source_rate_hz > 10000.0)
    bad("source rate " + std::to_string(source_rate_hz) + " Hz must be in [0.1, 10000]");
  if (!(length_s > 0.0) || !std::isfinite(length_s) || length_s > 3600.0)
    bad("length " + std::to_string(length_s) + " s must be in (0, 3600]");
  if (stride < 1 || stride > 1000) bad("stride " + std::to_string(stride) + " must be in 1..1000");
  if (frames < 1 || frames > 10000) bad("frames " + std::to_string(frames) + " must be in 1..10000");
  if (!(max_gap_s > 0.0) || !std::isfinite(max_gap_s)) bad("max gap " + std::to_string(max_gap_s) + " s must be > 0");
  if (max_gap_s * source_rate_hz < 1.0)
    bad("max gap " + std::to_string(max_gap_s) + " s is shorter than one source period (" +
        std::to_string(1.0 / source_rate_hz) + " s): every field would restart the window");
  if (!(tolerance >= 0.0) || tolerance > 0.5) bad("tolerance " + std::to_string(tolerance) + " must be in [0, 0.5]");
  if (rows < 0 || cols < 0 || (rows == 0) != (cols == 0))
    bad("expected grid " + std::to_string(rows) + "x" + std::to_string(cols) + " must be both 0 (any) or both > 0");
}

int64_t WindowConfig::period_ns() const { return std::llround(1e9 / source_rate_hz); }

int64_t WindowConfig::sample_span_ns() const { return static_cast<int64_t>(frames - 1) * stride * period_ns(); }

std::string_view status_name(PushStatus s) {
  switch (s) {
    case PushStatus::Accepted: return "accepted";
    case PushStatus::ResetGap: return "reset_gap";
    case PushStatus::ResetGrid: return "reset_grid";
    case PushStatus::ResetBackwards: return "reset_backwards";
    case PushStatus::Duplicate: return "duplicate";
    case PushStatus::OutOfOrder: return "out_of_order";
    case PushStatus::WrongGrid: return "wrong_grid";
    case PushStatus::Invalid: return "invalid";
  }
  return "unknown";
}

EventWindow::EventWindow(WindowConfig config) : config_(config) {
  config_.validate();
  period_ns_ = config_.period_ns();
  keep_ns_ = std::max<int64_t>(std::llround(config_.length_s * 1e9), config_.sample_span_ns());
  // A bound on memory whatever the stamps (a denser stream is thinned, see trim()).
  max_fields_ = static_cast<size_t>(std::max<int64_t>(64, 4 * (keep_ns_ / period_ns_ + 2)));
}

int64_t EventWindow::newest_ns() const { return fields_.empty() ? 0 : fields_.back().stamp_ns; }
int64_t EventWindow::oldest_ns() const { return fields_.empty() ? 0 : fields_.front().stamp_ns; }

void EventWindow::clear() {
  fields_.clear();
  rows_ = cols_ = 0;
}

void EventWindow::restart(const Field& field, int64_t stamp_ns) {
  fields_.clear();
  fields_.push_back({stamp_ns, field});
  rows_ = field.rows;
  cols_ = field.cols;
}

void EventWindow::trim() {
  const int64_t boundary = sat_sub(fields_.back().stamp_ns, keep_ns_);
  // Keep one field at or before the boundary: the oldest sample time may need it for interpolation.
  while (fields_.size() >= 2 && fields_[1].stamp_ns <= boundary) fields_.pop_front();
  // A stream much denser than nominal: thin it instead of losing history, dropping the field whose
  // neighbours are closest together (the time coverage stays; the newest and oldest are kept).
  while (fields_.size() > max_fields_) {
    size_t best = 1;
    int64_t best_span = std::numeric_limits<int64_t>::max();
    for (size_t i = 1; i + 1 < fields_.size(); ++i) {
      const int64_t span = fields_[i + 1].stamp_ns - fields_[i - 1].stamp_ns;
      if (span < best_span) {
        best_span = span;
        best = i;
      }
    }
    fields_.erase(fields_.begin() + static_cast<std::ptrdiff_t>(best));
  }
}

PushStatus EventWindow::push(const Field& f, int64_t stamp_ns) {
  const size_t cells = static_cast<size_t>(std::max(f.rows, 0)) * static_cast<size_t>(std::max(f.cols, 0));
  if (f.rows <= 0 || f.cols <= 0 || f.dx.size() != cells || f.dy.size() != cells) {
    ++counters_.invalid;
    last_event_ = "dropped a field of grid " + std::to_string(f.rows) + "x" + std::to_string(f.cols) + " with " +
                  std::to_string(f.dx.size()) + "/" + std::to_string(f.dy.size()) + " dx/dy values";
    return PushStatus::Invalid;
  }
  if (!all_finite(f.dx) || !all_finite(f.dy)) {
    ++counters_.invalid;
    last_event_ = "dropped a field with a non-finite value at stamp " + stamp_text(stamp_ns);
    return PushStatus::Invalid;
  }
  if (config_.rows > 0 && (f.rows != config_.rows || f.cols != config_.cols)) {
    ++counters_.wrong_grid;
    last_event_ = "dropped a " + std::to_string(f.rows) + "x" + std::to_string(f.cols) + " field: the model reads " +
                  std::to_string(config_.rows) + "x" + std::to_string(config_.cols);
    return PushStatus::WrongGrid;
  }
  if (fields_.empty()) {
    restart(f, stamp_ns);
    ++counters_.accepted;
    return PushStatus::Accepted;
  }
  if (f.rows != rows_ || f.cols != cols_) {
    last_event_ = "grid changed from " + std::to_string(rows_) + "x" + std::to_string(cols_) + " to " +
                  std::to_string(f.rows) + "x" + std::to_string(f.cols) + " at stamp " + stamp_text(stamp_ns) +
                  ": window restarted";
    restart(f, stamp_ns);
    ++counters_.accepted;
    ++counters_.reset_grid;
    return PushStatus::ResetGrid;
  }
  const int64_t d = sat_sub(stamp_ns, fields_.back().stamp_ns);
  if (d == 0) {
    ++counters_.duplicate;
    last_event_ = "dropped a field with the same stamp as the previous one (" + stamp_text(stamp_ns) + ")";
    return PushStatus::Duplicate;
  }
  if (d < 0) {
    if (d < -keep_ns_) {
      last_event_ = "stamp jumped back by " + seconds(-d) + " to " + stamp_text(stamp_ns) +
                    " (source restarted?): window restarted";
      restart(f, stamp_ns);
      ++counters_.accepted;
      ++counters_.reset_backwards;
      return PushStatus::ResetBackwards;
    }
    ++counters_.out_of_order;
    last_event_ = "dropped a field " + seconds(-d) + " older than the newest one (stamp " + stamp_text(stamp_ns) + ")";
    return PushStatus::OutOfOrder;
  }
  if (static_cast<double>(d) > config_.max_gap_s * 1e9) {
    last_event_ = "gap of " + seconds(d) + " before stamp " + stamp_text(stamp_ns) + " (max " +
                  seconds(std::llround(config_.max_gap_s * 1e9)) + "): window restarted";
    restart(f, stamp_ns);
    ++counters_.accepted;
    ++counters_.reset_gap;
    return PushStatus::ResetGap;
  }
  fields_.push_back({stamp_ns, f});
  trim();
  ++counters_.accepted;
  return PushStatus::Accepted;
}

bool EventWindow::ready() const {
  if (fields_.empty()) return false;
  const auto tol = static_cast<int64_t>(config_.tolerance * static_cast<double>(period_ns_));
  const int64_t first_sample = sat_sub(fields_.back().stamp_ns, config_.sample_span_ns());
  return first_sample >= sat_sub(fields_.front().stamp_ns, tol);
}

Sampled EventWindow::sample() const {
  if (!ready()) {
    throw Error("event window: not ready (" + std::to_string(fields_.size()) + " fields over " +
                seconds(sat_sub(newest_ns(), oldest_ns())) + ", needs " + seconds(config_.sample_span_ns()) + ")");
  }
  const auto tol = static_cast<int64_t>(config_.tolerance * static_cast<double>(period_ns_));
  const int64_t step = static_cast<int64_t>(config_.stride) * period_ns_;
  Sampled out;
  out.frames.reserve(static_cast<size_t>(config_.frames));
  out.stamps_ns.reserve(static_cast<size_t>(config_.frames));
  for (int k = config_.frames - 1; k >= 0; --k) {
    const int64_t t = fields_.back().stamp_ns - static_cast<int64_t>(k) * step;
    auto b = std::lower_bound(fields_.begin(), fields_.end(), t,
                              [](const Entry& e, int64_t v) { return e.stamp_ns < v; });
    // b: first field at or after t (exists: t <= newest). a: the one before it, if any.
    const Entry* nearest = &*b;
    const Entry* a = b == fields_.begin() ? nullptr : &*(b - 1);
    if (a != nullptr && t - a->stamp_ns < b->stamp_ns - t) nearest = a;
    if (std::llabs(nearest->stamp_ns - t) <= tol || a == nullptr) {
      // a == nullptr only when t is within tolerance before the oldest field (ready() guarantees it).
      out.frames.push_back(nearest->field);
      out.stamps_ns.push_back(nearest->stamp_ns);
      out.interpolated_at.push_back(0);
      continue;
    }
    const float w = static_cast<float>(static_cast<double>(t - a->stamp_ns) / static_cast<double>(b->stamp_ns - a->stamp_ns));
    Field f = b->field;
    for (size_t i = 0; i < f.dx.size(); ++i) {
      f.dx[i] = (1.f - w) * a->field.dx[i] + w * b->field.dx[i];
      f.dy[i] = (1.f - w) * a->field.dy[i] + w * b->field.dy[i];
    }
    out.frames.push_back(std::move(f));
    out.stamps_ns.push_back(t);
    out.interpolated_at.push_back(1);
    ++out.interpolated;
  }
  ++counters_.samples;
  counters_.interpolated += static_cast<uint64_t>(out.interpolated);
  return out;
}

Cadence::Cadence(int every) : every_(every) {
  if (every < 1) throw InvalidInput("output cadence: every " + std::to_string(every) + " fields must be >= 1");
}

bool Cadence::due(PushStatus status, bool ready) {
  if (is_reset(status)) since_ = -1;
  if (!accepted(status)) return false;
  if (!ready) {
    since_ = -1;
    return false;
  }
  if (since_ < 0 || ++since_ >= every_) {
    since_ = 0;
    return true;
  }
  return false;
}

EventStream::Step EventStream::push(const Field& field, int64_t stamp_ns) {
  Step step{window_.push(field, stamp_ns), std::nullopt};
  if (cadence_.due(step.status, window_.ready())) step.window = window_.sample();
  return step;
}

void DurationStats::add(int64_t ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (values_.size() < capacity_) values_.push_back(ns);
}

DurationStats::Summary DurationStats::take() {
  std::vector<int64_t> v;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    v.swap(values_);
  }
  return summarize(std::move(v));
}

DurationStats::Summary DurationStats::summarize(std::vector<int64_t> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double p) {
    const auto n = static_cast<double>(v.size());
    const auto k = static_cast<size_t>(std::max(1.0, std::ceil(p / 100.0 * n)));
    return v[std::min(k, v.size()) - 1];
  };
  s.count = v.size();
  s.p50_ns = rank(50);
  s.p90_ns = rank(90);
  s.p99_ns = rank(99);
  s.max_ns = v.back();
  return s;
}

}  // namespace tactile::inference
