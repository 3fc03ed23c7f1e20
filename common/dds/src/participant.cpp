#include "tactile/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <algorithm>

namespace tactile::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

void check(ReturnCode_t rc, const char* what, const char* file, int line) {
  if (rc == ReturnCode_t::RETCODE_OK) return;
  throw DdsError(std::string(what) + " failed with return code " + std::to_string(rc()) + " at " + file + ":" +
                 std::to_string(line));
}

ParticipantCore::~ParticipantCore() {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

uint32_t shm_segment_for(uint64_t sample_bytes_of_all_writers, int depth) {
  const uint64_t want =
      sample_bytes_of_all_writers * static_cast<uint64_t>(std::max(depth, 1)) + kDefaultShmSegmentBytes;
  return static_cast<uint32_t>(std::clamp<uint64_t>(want, kDefaultShmSegmentBytes, uint64_t{1} << 30));
}

namespace {
/// Fast DDS's built-in transports (no XML profile chose any) become the same pair, shared memory and UDPv4, as
/// user transports: the shared-memory segment at least segment_bytes, the UDP socket buffers kUdpSocketBufferBytes
/// (the kernel's default, 208 KiB, holds a fifth of a camera image). Transports from an XML profile stay as they
/// are, except that a shared-memory descriptor smaller than segment_bytes is enlarged (a copy).
void tune_transports(fdds::DomainParticipantQos& qos, uint32_t segment_bytes) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  segment_bytes = std::max(segment_bytes, kDefaultShmSegmentBytes);
  auto& transports = qos.transport().user_transports;
  if (qos.transport().use_builtin_transports && transports.empty()) {
    auto shm = std::make_shared<SharedMemTransportDescriptor>();
    shm->segment_size(segment_bytes);
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = kUdpSocketBufferBytes;
    udp->receiveBufferSize = kUdpSocketBufferBytes;
    transports.push_back(shm);
    transports.push_back(udp);
    qos.transport().use_builtin_transports = false;
    return;
  }
  for (auto& t : transports) {
    if (auto* shm = dynamic_cast<SharedMemTransportDescriptor*>(t.get())) {
      const uint32_t current = shm->segment_size() == 0 ? kDefaultShmSegmentBytes : shm->segment_size();
      if (current >= segment_bytes) continue;
      auto bigger = std::make_shared<SharedMemTransportDescriptor>(*shm);
      bigger->segment_size(segment_bytes);
      t = bigger;
    }
  }
}
}  // namespace

Participant::Participant(const ParticipantOptions& options) : core_(std::make_shared<ParticipantCore>()) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  core_->domain = options.domain ? *options.domain : domain_from_environment();
  core_->name = options.name;
  if (core_->domain < 0 || core_->domain > 232) {
    throw InvalidInput("domain id " + std::to_string(core_->domain) + " is outside 0..232");
  }
  // The factory reads FASTRTPS_DEFAULT_PROFILES_FILE only in its first create_participant*: before that its
  // default QoS is the built-in one, and a copy of it would silently override the XML default profile.
  factory->load_profiles();
  fdds::DomainParticipantQos qos;
  if (!options.profile.empty()) {
    if (factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot create a participant from XML profile '" + options.profile +
                     "' (is it defined in FASTRTPS_DEFAULT_PROFILES_FILE?)");
    }
  } else {
    qos = factory->get_default_participant_qos();
    qos.name(options.name);
  }
  tune_transports(qos, options.shm_segment_bytes);
  core_->participant = factory->create_participant(core_->domain, qos);
  if (core_->participant == nullptr) {
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(core_->domain) +
                   (options.profile.empty() ? std::string() : " from XML profile '" + options.profile + "'"));
  }
  core_->publisher = core_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  core_->subscriber = core_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core_->publisher == nullptr || core_->subscriber == nullptr) {
    throw DdsError("cannot create the publisher/subscriber of participant '" + options.name + "'");
  }
}

fdds::Topic* Participant::topic(const std::string& ros_name, fdds::TypeSupport type) {
  const std::string wire = ros_topic(ros_name);
  std::lock_guard<std::mutex> lock(core_->mutex);
  auto it = core_->topics.find(wire);
  if (it != core_->topics.end()) {
    if (it->second->get_type_name() != type.get_type_name()) {
      throw DdsError("topic '" + ros_name + "' is already used with type " + it->second->get_type_name() +
                     ", not " + type.get_type_name());
    }
    return it->second;
  }
  type.register_type(core_->participant);
  fdds::Topic* t = core_->participant->create_topic(wire, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw DdsError("cannot create topic '" + wire + "' of type " + type.get_type_name());
  core_->topics.emplace(wire, t);
  return t;
}

namespace {
template <class Q>
void apply(Q& qos, const QosSpec& q) {
  qos.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.depth;
}
}  // namespace

fdds::DataWriterQos writer_qos(const fdds::Publisher& pub, const QosSpec& q) {
  fdds::DataWriterQos qos = pub.get_default_datawriter_qos();
  apply(qos, q);
  // Large samples (camera images) are fragmented; asynchronous publishing keeps write() from blocking on
  // flow control and is required for reliable fragmented data.
  qos.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Fast DDS's default heartbeat period (3 s) would leave a lost event unrepaired for seconds.
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  return qos;
}

fdds::DataReaderQos reader_qos(const fdds::Subscriber& sub, const QosSpec& q) {
  fdds::DataReaderQos qos = sub.get_default_datareader_qos();
  apply(qos, q);
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return qos;
}

}  // namespace tactile::dds
