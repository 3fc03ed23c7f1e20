#include "tactile/core/shutdown.hpp"

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <mutex>
#include <thread>

namespace tactile {
namespace {

std::atomic<bool> g_requested{false};
std::mutex g_mutex;
std::condition_variable g_cv;

// The handler only sets a flag and writes to a self-pipe-free atomic; a watcher thread wakes the waiters,
// because notifying a condition variable is not async-signal-safe.
std::atomic<bool> g_signalled{false};

extern "C" void on_signal(int) { g_signalled.store(true); }

void watcher() {
  while (!g_requested.load()) {
    if (g_signalled.load()) {
      request_shutdown();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

void install_shutdown_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::thread(watcher).detach();
  });
}

bool shutdown_requested() { return g_requested.load(); }

void request_shutdown() {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_requested.store(true);
  }
  g_cv.notify_all();
}

bool wait_for_shutdown(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(g_mutex);
  g_cv.wait_for(lock, timeout, [] { return g_requested.load(); });
  return g_requested.load();
}

void wait_for_shutdown() {
  std::unique_lock<std::mutex> lock(g_mutex);
  g_cv.wait(lock, [] { return g_requested.load(); });
}

void reset_shutdown() {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_requested.store(false);
  g_signalled.store(false);
}

}  // namespace tactile
