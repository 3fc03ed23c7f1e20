#pragma once
// Shared option handling of the two interop peers (one per vendor, never linked together).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

struct PeerOptions {
  std::string mode;   // pub | sub
  std::string type;   // ROS 2 type name
  std::string topic;  // ROS 2 topic name (without rt/)
  uint64_t seed = 1;
  int count = 5;
  int period_ms = 50;
  double timeout_s = 20;
};

inline void add_peer_options(CLI::App& app, PeerOptions& o) {
  app.add_option("mode", o.mode, "pub or sub")->required()->check(CLI::IsMember({"pub", "sub"}));
  app.add_option("--type", o.type, "ROS 2 type name, e.g. tactile_msgs/msg/ContactEvent")->required();
  app.add_option("--topic", o.topic, "ROS 2 topic name")->required();
  app.add_option("--seed", o.seed, "fixture seed");
  app.add_option("--count", o.count, "samples to send / expect");
  app.add_option("--period-ms", o.period_ms, "time between samples");
  app.add_option("--timeout", o.timeout_s, "seconds to wait for a peer / for all samples");
}

inline bool wait_until(double timeout_s, const auto& pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}
