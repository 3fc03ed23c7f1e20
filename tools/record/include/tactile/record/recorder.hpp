#pragma once
// The recorder behind `tactile record`: discovers topics on a DDS domain as they appear, subscribes to the
// selected ones as raw serialized samples and writes them to MCAP (ros2 profile) exactly as received.
// The DDS side is the small Bus interface: Cyclone DDS by default (make_cyclone_bus); a secured domain
// will need a Fast DDS implementation, because DDS Security handshakes fail across the two vendors.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "tactile/mcap/ros2.hpp"
#include "tactile/mcap/writer.hpp"

namespace tactile::record {

/// A topic with publishers, as discovered.
struct BusTopic {
  std::string wire_topic;  ///< "rt/tactile/left/image_raw"
  std::string wire_type;   ///< "sensor_msgs::msg::dds_::Image_"
  std::vector<mcap::Ros2Qos> publishers;
};

/// One serialized sample, encapsulation header included.
struct BusSample {
  std::vector<uint8_t> payload;
  int64_t source_timestamp_ns = 0;     ///< the writer's timestamp
  int64_t reception_timestamp_ns = 0;  ///< system clock when taken
};

/// The DDS side of the recorder.
class Bus {
 public:
  virtual ~Bus() = default;
  /// Topics that have publishers now; waits up to timeout for discovery news.
  virtual std::vector<BusTopic> discover(std::chrono::milliseconds timeout) = 0;
  /// Starts delivering a topic's samples to on_sample, from a thread of the bus.
  virtual void subscribe(const BusTopic& topic, std::function<void(BusSample&&)> on_sample) = 0;
  /// Stops every subscription; no on_sample call is running or will run when it returns.
  virtual void stop() = 0;
};

/// Cyclone DDS bus (tactile::rawdds). domain unset: ROS_DOMAIN_ID, else 0.
std::unique_ptr<Bus> make_cyclone_bus(std::optional<int> domain);

/// Which topics to record, as `ros2 bag record` chooses them. Names are ROS 2 names ("/tactile/left/events").
struct Selection {
  bool all = false;                 ///< -a: every topic
  std::vector<std::string> topics;  ///< these topics
  std::string include_regex;        ///< -e: topics matching this (std::regex, ECMAScript, whole name)
  std::string exclude_regex;        ///< -x: never these
  bool include_hidden = false;      ///< also topics without the ROS 2 "rt/" prefix
  /// With nothing chosen, every project topic is recorded (as -a).
  bool matches(const std::string& ros_topic, bool is_ros) const;
  /// Throws InvalidInput naming a bad regular expression.
  void validate() const;
};

struct RecorderOptions {
  std::string output = "recording.mcap";
  mcap::WriterOptions writer;
  mcap::SplitOptions split;
  Selection selection;
};

struct TopicStats {
  std::string topic;  ///< ROS 2 name
  std::string type;   ///< ROS 2 type name
  uint64_t messages = 0;
  uint64_t bytes = 0;
  bool has_schema = false;
};

class Recorder {
 public:
  /// Opens the output (throws IoError) and validates the selection (InvalidInput).
  Recorder(Bus& bus, RecorderOptions options);
  ~Recorder();
  /// One discovery round: subscribes to new matching topics. Call repeatedly (e.g. every 100 ms).
  void poll(std::chrono::milliseconds timeout);
  /// Stops the subscriptions and closes the file(s). Idempotent.
  void stop();
  std::vector<TopicStats> topics() const;
  uint64_t messages() const { return messages_.load(); }
  uint64_t bytes() const { return bytes_.load(); }
  mcap::WriterStats writer_stats() const;
  std::vector<std::string> files() const;

 private:
  struct Entry {
    uint16_t channel = 0;
    TopicStats stats;
  };
  Bus& bus_;
  RecorderOptions opt_;
  mcap::RollingWriter writer_;
  mutable std::mutex mu_;
  std::map<std::string, std::unique_ptr<Entry>> subscribed_;  // by wire topic
  std::atomic<uint64_t> messages_{0};
  std::atomic<uint64_t> bytes_{0};
  bool stopped_ = false;
};

}  // namespace tactile::record
