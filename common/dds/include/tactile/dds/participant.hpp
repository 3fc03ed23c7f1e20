#pragma once
// A Fast DDS domain participant with the project's conventions: domain from ROS_DOMAIN_ID (default 0),
// XML profiles the Fast DDS way (FASTRTPS_DEFAULT_PROFILES_FILE; an optional named participant profile),
// topics created once per name with their ROS 2 wire names, every entity deleted on destruction.
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/types/TypesBase.h>

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "tactile/core/error.hpp"
#include "tactile/dds/naming.hpp"
#include "tactile/dds/qos.hpp"

namespace tactile::dds {

/// A DDS call failed; the message names the call, the return code and the source location.
class DdsError : public Error {
 public:
  using Error::Error;
};

/// Throws DdsError unless rc is RETCODE_OK.
void check(eprosima::fastrtps::types::ReturnCode_t rc, const char* what, const char* file, int line);
#define TACTILE_DDS_CHECK(call) ::tactile::dds::check((call), #call, __FILE__, __LINE__)

struct ParticipantOptions {
  /// Participant name shown by discovery tools (tactile topics, Fast DDS monitor).
  std::string name = "tactile";
  /// Domain id; unset: ROS_DOMAIN_ID, else 0.
  std::optional<int> domain;
  /// Name of a participant profile in the loaded XML profiles; empty: the default profile.
  std::string profile;
  /// Size of the shared-memory segment this participant sends from; 0: Fast DDS's default (512 KB). Every
  /// sample sent to a reader on this host is copied into this one segment (shared by all the participant's
  /// writers) and stays there until the reader has taken it; when it is full, Fast DDS silently reuses the
  /// oldest buffers still queued for readers, so a best-effort sample larger than a fraction of it loses
  /// fragments and is dropped (the image loss in docs/dds.md). Writers of large samples set it with
  /// shm_segment_for(). A minimum: an XML profile's larger segment stays, and a profile without shared memory
  /// (udp-only.xml) gets none.
  uint32_t shm_segment_bytes = 0;
};

/// Fast DDS's shared-memory segment size when none is given (SharedMemTransport, 2.9).
inline constexpr uint32_t kDefaultShmSegmentBytes = 512 * 1024;
/// UDP send and receive socket buffers of a participant without transports from an XML profile (as in
/// deploy/fastdds/udp-only.xml). The kernel caps them at net.core.wmem_max / rmem_max (4 MiB on the project's
/// machines, 208 KiB by default on Linux: raise it on hosts that receive images over the network).
inline constexpr uint32_t kUdpSocketBufferBytes = 4 * 1024 * 1024;

/// A shared-memory segment that holds `depth` samples of every writer: the sum of the writers' largest sample
/// sizes, in bytes, times depth (the keep-last depth of their QoS), plus room for the small traffic; never
/// below Fast DDS's default, at most 1 GiB.
uint32_t shm_segment_for(uint64_t sample_bytes_of_all_writers, int depth);

/// Shared state of a participant. Publishers and subscribers hold it, so the participant outlives them.
struct ParticipantCore {
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  std::mutex mutex;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics;
  int domain = 0;
  std::string name;
  ~ParticipantCore();
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options = {});
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain() const { return core_->domain; }
  const std::string& name() const { return core_->name; }
  const std::shared_ptr<ParticipantCore>& core() const { return core_; }

  /// The topic for a ROS 2 name ("tactile/left/events"), created on first use with its type registered.
  /// Throws DdsError if the name already has a topic of another type.
  eprosima::fastdds::dds::Topic* topic(const std::string& ros_name, eprosima::fastdds::dds::TypeSupport type);

 private:
  std::shared_ptr<ParticipantCore> core_;
};

/// QoS for writers and readers from a preset, over the defaults of the loaded XML profiles.
eprosima::fastdds::dds::DataWriterQos writer_qos(const eprosima::fastdds::dds::Publisher& pub, const QosSpec& q);
eprosima::fastdds::dds::DataReaderQos reader_qos(const eprosima::fastdds::dds::Subscriber& sub, const QosSpec& q);

}  // namespace tactile::dds
