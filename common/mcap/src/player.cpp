#include "tactile/mcap/player.hpp"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "tactile/core/error.hpp"
#include "tactile/core/time.hpp"

namespace tactile::mcap {

namespace {

struct Owned {
  const Channel* channel;
  uint32_t sequence;
  uint64_t log_time;
  uint64_t publish_time;
  std::vector<uint8_t> data;
};

struct Abort {};

/// Reads messages ahead of the clock in its own thread.
class ReadAhead {
 public:
  ReadAhead(Reader& r, const ReadOptions& o, size_t max_bytes) : max_bytes_(max_bytes) {
    thread_ = std::thread([this, &r, o] {
      try {
        const auto& channels = r.summary().channels;
        r.read_indexed(
            [&](const Channel& c, const MessageView& m) {
              Owned e{&channels.at(c.id), m.sequence, m.log_time, m.publish_time,
                      std::vector<uint8_t>(m.data, m.data + m.size)};
              std::unique_lock lock(mu_);
              space_.wait(lock, [&] { return stop_ || queue_.empty() || bytes_ + m.size <= max_bytes_; });
              if (stop_) throw Abort{};
              bytes_ += e.data.size();
              queue_.push_back(std::move(e));
              ready_.notify_one();
            },
            o);
      } catch (const Abort&) {
      } catch (...) {
        std::lock_guard lock(mu_);
        error_ = std::current_exception();
      }
      std::lock_guard lock(mu_);
      done_ = true;
      ready_.notify_all();
    });
  }
  ~ReadAhead() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    space_.notify_all();
    thread_.join();
  }
  /// Next message; false at the end. Waits at most 50 ms at a time so the caller can check its stop flag.
  enum class Got { Message, End, Wait };
  Got next(Owned& out) {
    std::unique_lock lock(mu_);
    ready_.wait_for(lock, std::chrono::milliseconds(50), [&] { return !queue_.empty() || done_; });
    if (!queue_.empty()) {
      out = std::move(queue_.front());
      queue_.pop_front();
      bytes_ -= out.data.size();
      space_.notify_one();
      return Got::Message;
    }
    if (done_) {
      if (error_) std::rethrow_exception(error_);
      return Got::End;
    }
    return Got::Wait;
  }

 private:
  size_t max_bytes_;
  std::mutex mu_;
  std::condition_variable ready_, space_;
  std::deque<Owned> queue_;
  size_t bytes_ = 0;
  bool stop_ = false, done_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

/// Waits until monotonic time due (sleeping, then spinning the last spin_ns); false if stop was set.
bool wait_until(int64_t due, int64_t spin_ns, const std::atomic<bool>& stop) {
  while (true) {
    if (stop.load()) return false;
    int64_t left = due - monotonic_ns();
    if (left <= 0) return true;
    if (left > spin_ns) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(left - spin_ns, 50'000'000)));
    } else {
      while (monotonic_ns() < due) {
      }
      return true;
    }
  }
}

/// Switches the calling thread to SCHED_FIFO for its lifetime, and back.
class RealtimeScope {
 public:
  explicit RealtimeScope(int priority) {
    if (priority <= 0) return;
    pthread_getschedparam(pthread_self(), &old_policy_, &old_param_);
    sched_param p{};
    p.sched_priority = std::clamp(priority, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
    int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (rc != 0) {
      spdlog::warn("replay: cannot use real-time priority {} ({}); timing may suffer on a busy machine", priority,
                   std::strerror(rc));
      return;
    }
    active_ = true;
  }
  ~RealtimeScope() {
    if (active_) pthread_setschedparam(pthread_self(), old_policy_, &old_param_);
  }

 private:
  bool active_ = false;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
};

}  // namespace

int64_t percentile(std::vector<int64_t> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  double idx = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  return v[static_cast<size_t>(idx + 0.5)];
}

Player::Player(Reader& reader, PlayOptions options) : reader_(reader), opt_(std::move(options)) {
  if (!(opt_.rate > 0)) throw InvalidInput("replay rate must be > 0, not " + std::to_string(opt_.rate));
  if (opt_.start_offset_ns < 0) throw InvalidInput("start offset must be >= 0");
  const Summary& s = reader_.summary();
  for (uint16_t c : opt_.channels) {
    if (!s.channels.count(c)) throw InvalidInput("no channel " + std::to_string(c) + " in " + reader_.name());
  }
  uint64_t file_first = s.statistics ? s.statistics->message_start_time : 0;
  uint64_t file_last = s.statistics ? s.statistics->message_end_time : std::numeric_limits<uint64_t>::max();
  if (!s.statistics && !s.chunk_indexes.empty()) {
    file_first = std::numeric_limits<uint64_t>::max();
    file_last = 0;
    for (const auto& ci : s.chunk_indexes) {
      file_first = std::min(file_first, ci.message_start_time);
      file_last = std::max(file_last, ci.message_end_time);
    }
  }
  first_ = std::max(opt_.start_time, file_first) + static_cast<uint64_t>(opt_.start_offset_ns);
  last_ = std::min(opt_.end_time, file_last);
}

PlayStats Player::play(const std::function<void(const PlayedMessage&)>& publish, const std::atomic<bool>& stop,
                       const std::function<void(uint64_t, uint64_t)>& progress) {
  PlayStats st;
  st.duration_s = last_ > first_ ? static_cast<double>(last_ - first_) * 1e-9 : 0.0;
  if (first_ > last_) return st;
  ReadOptions ro;
  ro.start_time = first_;
  ro.end_time = last_;
  ro.channels = opt_.channels;
  int64_t last_progress = 0;
  RealtimeScope realtime(opt_.realtime_priority);
  for (int loop = 0;; ++loop) {
    ReadAhead ahead(reader_, ro, opt_.read_ahead_bytes);
    int64_t t0 = monotonic_ns() + 1'000'000;  // a millisecond of head start for the read-ahead
    Owned m;
    while (true) {
      auto got = ahead.next(m);
      if (stop.load()) return st;
      if (got == ReadAhead::Got::Wait) continue;
      if (got == ReadAhead::Got::End) break;
      int64_t due = t0 + static_cast<int64_t>(static_cast<double>(m.log_time - first_) / opt_.rate);
      if (!wait_until(due, opt_.spin_ns, stop)) return st;
      int64_t now = monotonic_ns();
      st.lateness_ns.push_back(now - due);
      PlayedMessage pm{m.channel, m.sequence, m.log_time, m.publish_time, &m.data, due, loop};
      publish(pm);
      st.messages++;
      if (progress && now - last_progress >= 100'000'000) {
        last_progress = now;
        progress(m.log_time - first_, st.messages);
      }
    }
    st.loops = loop + 1;
    if (!opt_.loop || stop.load()) break;
  }
  if (progress) progress(last_ - first_, st.messages);
  return st;
}

}  // namespace tactile::mcap
