#pragma once
// Raw (serialized) DDS samples over Cyclone DDS. A topic is opened by name and wire type name alone, with no
// generated code: readers hand out the payload exactly as the writer sent it (4-byte encapsulation header
// included) and writers send given bytes unchanged. Used by the tools; services use tactile::dds (Fast DDS).
//
// Configuration the Cyclone way: CYCLONEDDS_URI (a file or inline XML). Domain: ROS_DOMAIN_ID, default 0.
#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tactile/core/error.hpp"

namespace tactile::rawdds {

class DdsError : public Error {
 public:
  using Error::Error;
};

/// Throws DdsError naming the call and Cyclone's message if rc < 0; returns rc otherwise.
dds_return_t check(dds_return_t rc, const char* what, const char* file, int line);
#define TACTILE_CYCLONE_CHECK(call) ::tactile::rawdds::check((call), #call, __FILE__, __LINE__)

struct Qos {
  bool reliable = false;
  bool transient_local = false;
  int depth = 5;
  bool operator==(const Qos&) const = default;
};
/// Presets with the same names and meaning as tactile::dds (sensor, reliable, state).
Qos qos_from_name(const std::string& name);
std::string describe(const Qos& q);

/// A DDS domain participant. Domain unset: ROS_DOMAIN_ID, else 0.
class Participant {
 public:
  explicit Participant(std::optional<int> domain = std::nullopt);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t handle() const { return handle_; }
  int domain() const { return domain_; }

 private:
  dds_entity_t handle_ = 0;
  int domain_ = 0;
};

struct RawSample {
  std::vector<uint8_t> payload;  ///< the serialized sample, encapsulation header included
  int64_t source_timestamp_ns = 0;
  int64_t reception_timestamp_ns = 0;  ///< system clock when this process took it
  dds_instance_handle_t publication_handle = 0;
};

/// A raw topic on a participant: wire topic name ("rt/tactile/left/events") and wire type name
/// ("tactile_msgs::msg::dds_::ContactEvent_").
class RawTopic {
 public:
  RawTopic(const Participant& p, const std::string& wire_topic, const std::string& wire_type);
  dds_entity_t handle() const { return handle_; }
  const std::string& name() const { return name_; }
  const std::string& type_name() const { return type_; }

 private:
  dds_entity_t handle_ = 0;
  std::string name_;
  std::string type_;
};

class RawReader {
 public:
  RawReader(const Participant& p, const RawTopic& topic, const Qos& q);
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;
  /// Waits up to timeout for data, then takes everything available (possibly nothing).
  std::vector<RawSample> take(std::chrono::milliseconds timeout);
  /// Number of matched writers.
  int matched() const;

 private:
  dds_entity_t reader_ = 0;
  dds_entity_t waitset_ = 0;
  dds_entity_t condition_ = 0;
};

class RawWriter {
 public:
  RawWriter(const Participant& p, const RawTopic& topic, const Qos& q);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;
  /// Sends payload (encapsulation header included) byte for byte; source timestamp now or the given one.
  /// Throws InvalidInput for a payload shorter than its 4-byte header.
  void write(std::span<const uint8_t> payload, std::optional<int64_t> source_timestamp_ns = std::nullopt);
  /// Number of matched readers.
  int matched() const;

 private:
  dds_entity_t writer_ = 0;
};

/// dds_qos_t from a Qos (caller deletes with dds_delete_qos).
dds_qos_t* make_qos(const Qos& q);
/// Reliability, durability and history of a discovered endpoint's QoS.
Qos read_qos(const dds_qos_t* qos);

}  // namespace tactile::rawdds
