#pragma once
// A thread that runs a handler on the newest job handed to it (no DDS). The services' DDS callbacks only
// push fields into their windows and hand the due window over; the network runs here, so a slow forward pass
// never stalls the middleware's receive thread. If a job is still waiting when a newer one arrives, the older
// one is dropped and counted (load shedding: the outputs stay fresh instead of falling behind).
//
//   tactile::inference::LatestWorker<Sampled> w([&](Sampled& s) { publish(classify(*model, s)); });
//   if (!w.submit(std::move(window))) ++skipped;
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace tactile::inference {

template <class Job>
class LatestWorker {
 public:
  using Handler = std::function<void(Job&)>;
  /// on_error gets the message of an exception the handler threw (the worker goes on with the next job).
  explicit LatestWorker(Handler handler, std::function<void(const std::string&)> on_error = {})
      : handler_(std::move(handler)), on_error_(std::move(on_error)), thread_([this] { loop(); }) {}
  ~LatestWorker() { stop(); }
  LatestWorker(const LatestWorker&) = delete;
  LatestWorker& operator=(const LatestWorker&) = delete;

  /// Hands a job over. False if it replaced a job that had not started yet (that one is dropped); also false
  /// (and the job dropped) after stop().
  bool submit(Job job) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return false;
    const bool replaced = pending_.has_value();
    if (replaced) ++replaced_;
    pending_ = std::move(job);
    ++submitted_;
    cv_.notify_all();
    return !replaced;
  }
  /// Blocks until no job is pending or running.
  void wait_idle() {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_cv_.wait(lock, [this] { return (!pending_ && !running_) || stopping_; });
  }
  /// Finishes the running job, drops a pending one, joins the thread. Idempotent.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      cv_.notify_all();
      idle_cv_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }
  uint64_t submitted() const { std::lock_guard<std::mutex> lock(mutex_); return submitted_; }
  uint64_t replaced() const { std::lock_guard<std::mutex> lock(mutex_); return replaced_; }
  uint64_t failed() const { std::lock_guard<std::mutex> lock(mutex_); return failed_; }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stopping_ || pending_.has_value(); });
      if (stopping_) return;
      Job job = std::move(*pending_);
      pending_.reset();
      running_ = true;
      lock.unlock();
      std::string error;
      try {
        handler_(job);
      } catch (const std::exception& e) {
        error = e.what();
        if (error.empty()) error = "unknown error";
      }
      if (!error.empty() && on_error_) on_error_(error);
      lock.lock();
      if (!error.empty()) ++failed_;
      running_ = false;
      if (!pending_) idle_cv_.notify_all();
    }
  }

  Handler handler_;
  std::function<void(const std::string&)> on_error_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable idle_cv_;
  std::optional<Job> pending_;
  bool running_ = false;
  bool stopping_ = false;
  uint64_t submitted_ = 0;
  uint64_t replaced_ = 0;
  uint64_t failed_ = 0;
  std::thread thread_;  // last: starts after every other member exists
};

}  // namespace tactile::inference
