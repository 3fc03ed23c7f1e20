#pragma once
// Fast DDS endpoints for any project type chosen at run time by its ROS 2 name, exchanging serialized
// samples (XCDR1, encapsulation header included) with the caller. A GenericWriter deserializes the given bytes
// into the generated type and writes it, so what goes on the wire is Fast DDS's own serialization; a
// GenericReader hands out each received sample as Fast DDS serializes it. This is the Fast DDS path for
// tools (a DDS-Security domain cannot mix vendors) and the Fast DDS side of the cross-vendor tests.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tactile/dds/participant.hpp"

namespace tactile::dds {

/// The generated TopicDataType of a project type ("tactile_msgs/msg/ContactEvent"); throws InvalidInput
/// naming the type if the project has none of that name.
std::unique_ptr<eprosima::fastdds::dds::TopicDataType> make_topic_data_type(const std::string& ros_type);
/// ROS 2 names of every type make_topic_data_type() knows.
std::vector<std::string> generic_types();

class GenericWriter {
 public:
  GenericWriter(Participant& p, const std::string& topic, const std::string& ros_type, const QosSpec& q);
  ~GenericWriter();
  GenericWriter(const GenericWriter&) = delete;
  GenericWriter& operator=(const GenericWriter&) = delete;
  /// Throws InvalidInput if the bytes are not a valid sample of the type.
  void write(std::span<const uint8_t> serialized);
  int matched() const;
  /// Blocks until every matched reliable reader acknowledged all samples, or the timeout; true if they did.
  bool wait_for_acks(std::chrono::milliseconds timeout);
  /// The wire type name the writer registered (e.g. "tactile_msgs::msg::dds_::ContactEvent_").
  std::string wire_type() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class GenericReader {
 public:
  using Callback = std::function<void(std::vector<uint8_t> serialized, int64_t source_timestamp_ns)>;
  GenericReader(Participant& p, const std::string& topic, const std::string& ros_type, const QosSpec& q, Callback cb);
  ~GenericReader();
  GenericReader(const GenericReader&) = delete;
  GenericReader& operator=(const GenericReader&) = delete;
  int matched() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactile::dds
