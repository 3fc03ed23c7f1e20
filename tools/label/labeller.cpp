#include "labeller.hpp"

#include <cmath>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"

namespace tactile::label {

std::vector<ScriptedKey> parse_keys(const std::string& text) {
  std::vector<ScriptedKey> keys;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto at = item.find('@');
    if (at != 1) throw InvalidInput("--keys: '" + item + "' is not KEY@SECONDS (e.g. 1@2.5)");
    const char k = item[0];
    if (!((k >= '1' && k <= '7') || k == 'u' || k == 'r' || k == 'p' || k == 's' || k == 'q')) {
      throw InvalidInput("--keys: '" + std::string(1, k) + "' in '" + item + "' is not a key (1-7, u, r, p, s, q)");
    }
    double t = 0;
    try {
      size_t n = 0;
      t = std::stod(item.substr(2), &n);
      if (n != item.size() - 2) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InvalidInput("--keys: '" + item.substr(2) + "' in '" + item + "' is not a time in seconds");
    }
    if (!std::isfinite(t) || t < 0) throw InvalidInput("--keys: time in '" + item + "' must be >= 0");
    keys.push_back({k, t});
  }
  std::stable_sort(keys.begin(), keys.end(), [](const ScriptedKey& a, const ScriptedKey& b) { return a.t < b.t; });
  return keys;
}

int delay_frames(double delay_ms, double rate_hz) {
  if (!(delay_ms >= 0) || !(rate_hz > 0)) throw InvalidInput("reaction delay must be >= 0 ms at a positive rate");
  return static_cast<int>(std::lround(delay_ms * rate_hz / 1000.0));
}

Labeller::Labeller(std::filesystem::path output, LabelOptions options, bool resume, dataset::Metadata metadata)
    : output_(std::move(output)), options_(std::move(options)) {
  if (options_.window_frames < 1) throw InvalidInput("window must hold at least one frame");
  if (options_.delay_frames < 0) throw InvalidInput("delay must not be negative");
  std::optional<dataset::Dataset> old;
  std::error_code ec;
  if (resume && std::filesystem::exists(output_, ec)) old = dataset::read_dataset(output_);
  if (old) {
    for (const auto& [k, v] : old->metadata) metadata.emplace(k, v);
  }
  writer_ = std::make_unique<dataset::Writer>(output_, metadata);
  if (old) {
    for (const auto& s : old->samples) {
      writer_->add(s);
      ++counts_[static_cast<size_t>(s.label)];
    }
    writer_->flush();
    spdlog::info("resuming {}: {} samples already labelled", output_.string(), old->samples.size());
  }
}

Labeller::~Labeller() {
  try {
    close();
  } catch (const std::exception& e) {
    spdlog::error("closing {} failed: {}", output_.string(), e.what());
  }
}

void Labeller::push(FieldFrame frame) {
  ++frames_seen_;
  ring_.push_back(std::move(frame));
  const size_t cap = static_cast<size_t>(options_.window_frames + options_.delay_frames + 2);
  while (ring_.size() > cap) ring_.pop_front();
}

Action Labeller::label(EventClass c) {
  Action a;
  a.label = c;
  if (ring_.empty()) {
    a.message = "no frame yet";
    return a;
  }
  const auto& newest = ring_.back();
  a.press_index = newest.index;
  a.press_stamp = newest.stamp;
  const size_t need = static_cast<size_t>(options_.window_frames + options_.delay_frames);
  if (ring_.size() < need) {
    a.message = "not enough frames yet (" + std::to_string(ring_.size()) + " of " + std::to_string(need) + ")";
    return a;
  }
  const size_t end = ring_.size() - static_cast<size_t>(options_.delay_frames);  // one past the window
  const size_t begin = end - static_cast<size_t>(options_.window_frames);
  dataset::Sample s;
  s.label = c;
  s.split = options_.split;
  s.object = options_.object;
  s.rate_hz = options_.rate_hz;
  for (size_t i = begin; i < end; ++i) {
    if (!ring_[i].valid) {
      a.message = "window holds frames without a tracking reference; wait for the reference";
      return a;
    }
    if (i > begin && ring_[i].index != ring_[i - 1].index + 1) {
      a.message = "window has a gap (frames " + std::to_string(ring_[i - 1].index) + " -> " +
                  std::to_string(ring_[i].index) + " lost); try again";
      return a;
    }
    if (i > begin && to_nanoseconds(ring_[i].stamp) - to_nanoseconds(ring_[i - 1].stamp) > options_.max_gap_ns) {
      a.message = "window has a gap of " +
                  std::to_string((to_nanoseconds(ring_[i].stamp) - to_nanoseconds(ring_[i - 1].stamp)) / 1'000'000) +
                  " ms between frames " + std::to_string(ring_[i - 1].index) + " and " + std::to_string(ring_[i].index) +
                  " (frames lost); try again";
      return a;
    }
    s.frames.push_back(ring_[i].field);
  }
  a.first_index = ring_[begin].index;
  a.last_index = ring_[end - 1].index;
  a.first_stamp = ring_[begin].stamp;
  a.last_stamp = ring_[end - 1].stamp;
  s.seed = a.last_index;  // not generated: the stream's frame index of the window's last frame, for traceability
  pending_.push_back(std::move(s));
  ++counts_[static_cast<size_t>(c)];
  while (static_cast<int>(pending_.size()) > options_.undo_depth) commit_oldest();
  a.ok = true;
  a.message = "saved " + std::string(event_name(c)) + " #" + std::to_string(count(c)) + ": frames " +
              std::to_string(a.first_index) + ".." + std::to_string(a.last_index) + " (delay " +
              std::to_string(options_.delay_frames) + " frames)";
  return a;
}

Action Labeller::undo() {
  Action a;
  if (pending_.empty()) {
    a.message = "nothing to undo";
    return a;
  }
  const auto& s = pending_.back();
  a.label = s.label;
  a.last_index = s.seed;
  a.first_index = s.seed + 1 - s.frames.size();
  --counts_[static_cast<size_t>(s.label)];
  a.ok = true;
  a.message = "undone: " + std::string(event_name(s.label)) + " (frames " + std::to_string(a.first_index) + ".." +
              std::to_string(a.last_index) + ")";
  pending_.pop_back();
  return a;
}

void Labeller::commit_oldest() {
  writer_->add(pending_.front());
  writer_->flush();
  pending_.pop_front();
}

void Labeller::close() {
  if (closed_) return;
  closed_ = true;
  while (!pending_.empty()) commit_oldest();
  writer_->close();
}

int Labeller::total() const {
  int t = 0;
  for (int c : counts_) t += c;
  return t;
}

ActionLog::ActionLog(const std::string& path) {
  if (path.empty()) return;
  out_.open(path);
  if (!out_) throw IoError("cannot write the action log '" + path + "'");
  out_ << "action,class,ok,press_frame,first_frame,last_frame,press_ns,first_ns,last_ns,message\n";
}

void ActionLog::write(const std::string& action, const Action& a) {
  if (!out_.is_open()) return;
  std::string msg = a.message;
  for (auto& ch : msg) {
    if (ch == ',' || ch == '\n') ch = ';';
  }
  out_ << action << ',' << event_name(a.label) << ',' << (a.ok ? 1 : 0) << ',' << a.press_index << ','
       << a.first_index << ',' << a.last_index << ',' << to_nanoseconds(a.press_stamp) << ','
       << to_nanoseconds(a.first_stamp) << ',' << to_nanoseconds(a.last_stamp) << ',' << msg << '\n';
  out_.flush();
}

}  // namespace tactile::label
