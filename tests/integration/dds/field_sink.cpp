// A Fast DDS consumer of DisplacementFields built on tactile::dds exactly as the services are: it counts the
// fields its callback sees and publishes Diagnostics; at the end it prints "good=N rejected=M reasons=...".
#include <atomic>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "tactile/dds/diagnostics.hpp"

int main(int argc, char** argv) {
  CLI::App app{"field sink"};
  int expect = 10;
  double timeout = 30;
  app.add_option("--expect", expect);
  app.add_option("--timeout", timeout);
  CLI11_PARSE(app, argc, argv);
  tactile::log::init("field-sink");
  tactile::dds::Participant p({.name = "field-sink"});
  std::atomic<int> good{0};
  tactile::dds::Subscriber<tactile_msgs::msg::DisplacementField> sub(
      p, "tactile/test/displacement", tactile::dds::qos(tactile::dds::QosPreset::Reliable),
      [&](const tactile_msgs::msg::DisplacementField& m, const tactile::dds::ReceiveInfo&) {
        // A dropped message must never get here: check the invariant again.
        if (m.dx().size() == static_cast<size_t>(m.rows()) * m.cols()) ++good;
      });
  tactile::dds::DiagnosticsReporter diag(p, "field-sink", "test", {&sub.stats()}, {}, std::chrono::milliseconds(200));
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout * 1000));
  while (good.load() < expect && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  diag.report();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the last Diagnostics go out
  auto snap = sub.stats().take();
  std::printf("good=%d rejected=%llu reasons=", good.load(), static_cast<unsigned long long>(snap.rejected));
  for (auto& [k, v] : snap.rejected_by_reason) std::printf("%s:%llu,", k.c_str(), static_cast<unsigned long long>(v));
  std::printf("\n");
  return good.load() == expect ? 0 : 1;
}
