#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <thread>

#include "tactile/core/error.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/core/time.hpp"
#include "tactile/launch/launch.hpp"

namespace tactile::launch {
namespace {

struct Child {
  const Process* proc;
  pid_t pid = -1;
  int out_fd = -1;
  std::string pending;
  bool running = false;
  int status = 0;
  bool stopped_by_us = false;
};

std::string resolve(const std::string& command, const std::string& bin_dir) {
  if (command.find('/') != std::string::npos) return command;
  if (!bin_dir.empty()) {
    const std::string p = bin_dir + "/" + command;
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  return command;  // execvp searches PATH
}

void flush_lines(Child& c, bool all) {
  size_t pos;
  while ((pos = c.pending.find('\n')) != std::string::npos) {
    std::printf("[%s] %s\n", c.proc->name.c_str(), c.pending.substr(0, pos).c_str());
    c.pending.erase(0, pos + 1);
  }
  if (all && !c.pending.empty()) {
    std::printf("[%s] %s\n", c.proc->name.c_str(), c.pending.c_str());
    c.pending.clear();
  }
  std::fflush(stdout);
}

void start(Child& c, const LaunchFile& f, const SuperviseOptions& o) {
  int fds[2];
  if (pipe(fds) != 0) throw Error("pipe failed: " + std::string(std::strerror(errno)));
  const std::string path = resolve(c.proc->command, o.bin_dir);
  const pid_t pid = fork();
  if (pid < 0) throw Error("fork failed: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    setpgid(0, 0);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    for (const auto& [k, v] : f.environment) setenv(k.c_str(), v.c_str(), 1);
    for (const auto& [k, v] : c.proc->environment) setenv(k.c_str(), v.c_str(), 1);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(path.c_str()));
    for (const auto& a : c.proc->args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(path.c_str(), argv.data());
    std::fprintf(stderr, "cannot run '%s': %s\n", path.c_str(), std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  c.running = true;
  std::printf("[launch] started %s (pid %d): %s", c.proc->name.c_str(), pid, path.c_str());
  for (const auto& a : c.proc->args) std::printf(" %s", a.c_str());
  std::printf("\n");
  std::fflush(stdout);
}

void pump(std::vector<Child>& children, int timeout_ms) {
  std::vector<pollfd> pfds;
  std::vector<Child*> owners;
  for (auto& c : children) {
    if (c.out_fd >= 0) {
      pfds.push_back({c.out_fd, POLLIN, 0});
      owners.push_back(&c);
    }
  }
  if (pfds.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return;
  }
  if (poll(pfds.data(), pfds.size(), timeout_ms) <= 0) return;
  char buf[4096];
  for (size_t i = 0; i < pfds.size(); ++i) {
    if (!(pfds[i].revents & (POLLIN | POLLHUP))) continue;
    for (;;) {
      const ssize_t n = read(pfds[i].fd, buf, sizeof buf);
      if (n > 0) {
        owners[i]->pending.append(buf, static_cast<size_t>(n));
        continue;
      }
      if (n == 0) {
        close(owners[i]->out_fd);
        owners[i]->out_fd = -1;
        flush_lines(*owners[i], true);
      }
      break;
    }
    flush_lines(*owners[i], false);
  }
}

bool reap(std::vector<Child>& children) {
  bool required_ended = false;
  for (auto& c : children) {
    if (!c.running) continue;
    int st = 0;
    if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
      c.running = false;
      c.status = st;
      std::printf("[launch] %s exited (%s %d)\n", c.proc->name.c_str(), WIFEXITED(st) ? "code" : "signal",
                  WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st));
      std::fflush(stdout);
      if (c.proc->required && !c.stopped_by_us) required_ended = true;
    }
  }
  return required_ended;
}

}  // namespace

int supervise(const LaunchFile& f, const SuperviseOptions& o) {
  install_shutdown_handlers();
  std::vector<Child> children(f.processes.size());
  for (size_t i = 0; i < f.processes.size(); ++i) children[i].proc = &f.processes[i];
  const int64_t t0 = monotonic_ns();
  auto expired = [&] { return o.duration.count() > 0 && monotonic_ns() - t0 >= o.duration.count() * 1'000'000; };
  bool required_ended = false;
  for (auto& c : children) {
    const int64_t start_at = monotonic_ns() + static_cast<int64_t>(c.proc->delay_s * 1e9);
    while (monotonic_ns() < start_at && !shutdown_requested() && !required_ended) {
      pump(children, 20);
      required_ended = reap(children);
    }
    if (shutdown_requested() || required_ended) break;
    start(c, f, o);
  }
  while (!shutdown_requested() && !required_ended && !expired()) {
    pump(children, 50);
    required_ended = reap(children);
    bool any = false;
    for (auto& c : children) any = any || c.running;
    if (!any) break;
  }
  // Stop: SIGINT to every process group, then SIGKILL after the grace period.
  for (auto& c : children) {
    if (c.running) {
      c.stopped_by_us = true;
      kill(-c.pid, SIGINT);
    }
  }
  const int64_t deadline = monotonic_ns() + static_cast<int64_t>(o.grace_s * 1e9);
  for (;;) {
    pump(children, 50);
    reap(children);
    bool any = false;
    for (auto& c : children) any = any || c.running;
    if (!any) break;
    if (monotonic_ns() > deadline) {
      for (auto& c : children) {
        if (c.running) {
          std::printf("[launch] %s did not stop within %.1f s: killing it\n", c.proc->name.c_str(), o.grace_s);
          kill(-c.pid, SIGKILL);
        }
      }
    }
  }
  for (auto& c : children) {
    while (c.out_fd >= 0) pump(children, 10);
  }
  int rc = 0;
  for (auto& c : children) {
    if (!c.proc->required || c.pid < 0) continue;
    const bool clean = (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0) ||
                       (c.stopped_by_us && WIFSIGNALED(c.status) && WTERMSIG(c.status) == SIGINT) ||
                       (c.stopped_by_us && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 130);
    if (!clean) rc = 1;
  }
  return rc;
}

}  // namespace tactile::launch
