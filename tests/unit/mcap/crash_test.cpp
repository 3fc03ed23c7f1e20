// Crash safety: a writer process killed with SIGKILL leaves a file that recover() completes, losing at
// most the chunk that was open (chunks close at least every chunk_max_duration).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "tactile/core/time.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/mcap/recover.hpp"
#include "util.hpp"

using namespace tactile::mcap;
using namespace tactile::mcap::test;

namespace {

/// Child: writes messages "i" with log_time = monotonic ns, reporting each log time on fd after the
/// write() call returns; after `burst` messages (0 = never) it stops writing and idles until killed.
[[noreturn]] void child_main(const std::string& path, int fd, int burst, int64_t chunk_duration_ns) {
  WriterOptions opt;
  opt.chunk_max_duration_ns = chunk_duration_ns;
  Writer w(path, opt);
  uint16_t s = w.add_schema("std_msgs/msg/Header", "ros2msg", header_schema());
  uint16_t c = w.add_channel(s, "/h", "cdr");
  for (int i = 0;; ++i) {
    if (burst > 0 && i == burst) {
      while (true) ::pause();
    }
    uint64_t t = static_cast<uint64_t>(tactile::monotonic_ns());
    auto d = header_cdr(i, 0, std::string(200, 'x'));
    w.write(c, t, t, d.data(), d.size());
    if (::write(fd, &t, sizeof t) != sizeof t) ::_exit(3);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

struct Child {
  pid_t pid;
  int fd;
};

Child start_child(const std::string& path, int burst, int64_t chunk_duration_ns) {
  int p[2];
  if (::pipe(p) != 0) throw std::runtime_error("pipe");
  pid_t pid = ::fork();
  if (pid == 0) {
    ::close(p[0]);
    child_main(path, p[1], burst, chunk_duration_ns);
  }
  ::close(p[1]);
  return {pid, p[0]};
}

/// Reads log times the child reported until n have arrived (or the child died).
std::vector<uint64_t> read_reports(int fd, size_t n) {
  std::vector<uint64_t> v;
  uint64_t t;
  while (v.size() < n && ::read(fd, &t, sizeof t) == sizeof t) v.push_back(t);
  return v;
}

void kill_child(const Child& c) {
  ::kill(c.pid, SIGKILL);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  ::close(c.fd);
}

uint64_t recovered_messages(const std::string& in, const std::string& out, std::vector<uint64_t>* times = nullptr) {
  RecoverReport rep = recover(in, out);
  DoctorReport d = doctor(out);
  EXPECT_TRUE(d.ok) << (d.problems.empty() ? "" : d.problems.front());
  if (times) {
    Reader r(out);
    r.read_indexed([&](const Channel&, const MessageView& m) { times->push_back(m.log_time); });
  }
  return rep.messages;
}

}  // namespace

TEST(McapCrash, IdleWriterFlushesItsOpenChunkByTime) {
  // 50 messages, then silence: the open chunk must still reach the file (time-based close), so a kill
  // during the silence loses nothing.
  std::string path = tmp_path("crash_idle.mcap"), out = tmp_path("crash_idle_rec.mcap");
  Child c = start_child(path, 50, 200'000'000);
  auto reports = read_reports(c.fd, 50);
  ASSERT_EQ(reports.size(), 50u);
  // Poll the file (not a timing assertion: we wait for the behaviour, with a generous bound).
  uint64_t n = 0;
  for (int i = 0; i < 100 && n < 50; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::string snap = tmp_path("crash_idle_snap.mcap");
    write_file(snap, read_file(path));
    n = recover(snap, out).messages;
  }
  kill_child(c);
  EXPECT_EQ(n, 50u);
  EXPECT_EQ(recovered_messages(path, out), 50u);
}

TEST(McapCrash, KilledMidStreamLosesAtMostTheOpenChunk) {
  std::string path = tmp_path("crash_stream.mcap"), out = tmp_path("crash_stream_rec.mcap");
  constexpr int64_t kChunkDuration = 100'000'000;
  Child c = start_child(path, 0, kChunkDuration);
  auto reports = read_reports(c.fd, 600);  // about 1.5 s of writing
  kill_child(c);
  ASSERT_EQ(reports.size(), 600u);
  std::vector<uint64_t> times;
  uint64_t n = recovered_messages(path, out, &times);
  ASSERT_GT(n, 0u);
  // What survives is exactly the first n messages written...
  for (size_t i = 0; i < times.size(); ++i) EXPECT_EQ(times[i], reports[i]) << i;
  // ... and what is lost spans at most 1 s of log time (the spec of issue 6), with chunks closed every 0.1 s.
  uint64_t lost_span = reports.back() - times.back();
  EXPECT_LE(lost_span, 1'000'000'000u) << "lost " << (reports.size() - n) << " messages";
}
