#include "tactile/rawdds/rawdds.hpp"

#include <chrono>
#include <cstdlib>

#include "raw_sertype.hpp"
#include "tactile/core/parse.hpp"

namespace tactile::rawdds {

dds_return_t check(dds_return_t rc, const char* what, const char* file, int line) {
  if (rc >= 0) return rc;
  throw DdsError(std::string(what) + " failed: " + dds_strretcode(rc) + " at " + file + ":" + std::to_string(line));
}

Qos qos_from_name(const std::string& name) {
  if (name == "sensor") return Qos{false, false, 5};
  if (name == "reliable") return Qos{true, false, 10};
  if (name == "state") return Qos{true, true, 1};
  throw InvalidInput("unknown QoS preset '" + name + "' (use sensor, reliable or state)");
}

std::string describe(const Qos& q) {
  return std::string(q.reliable ? "reliable" : "best_effort") + ", keep_last " + std::to_string(q.depth) + ", " +
         (q.transient_local ? "transient_local" : "volatile");
}

dds_qos_t* make_qos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  return qos;
}

Qos read_qos(const dds_qos_t* qos) {
  Qos q;
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  if (qos != nullptr && dds_qget_reliability(qos, &rel, &blocking)) q.reliable = rel == DDS_RELIABILITY_RELIABLE;
  dds_durability_kind_t dur;
  if (qos != nullptr && dds_qget_durability(qos, &dur)) q.transient_local = dur != DDS_DURABILITY_VOLATILE;
  dds_history_kind_t hk;
  int32_t depth = 0;
  if (qos != nullptr && dds_qget_history(qos, &hk, &depth)) q.depth = hk == DDS_HISTORY_KEEP_ALL ? 1000 : depth;
  return q;
}


Participant::Participant(std::optional<int> domain) : domain_(domain ? *domain : tactile::domain_from_environment()) {
  handle_ = dds_create_participant(static_cast<dds_domainid_t>(domain_), nullptr, nullptr);
  if (handle_ < 0) {
    throw DdsError(std::string("cannot create a Cyclone DDS participant on domain ") + std::to_string(domain_) +
                   ": " + dds_strretcode(handle_) + " (check CYCLONEDDS_URI)");
  }
}

Participant::~Participant() {
  if (handle_ > 0) dds_delete(handle_);
}

RawTopic::RawTopic(const Participant& p, const std::string& wire_topic, const std::string& wire_type)
    : name_(wire_topic), type_(wire_type) {
  ddsi_sertype* st = detail::make_raw_sertype(wire_type);
  handle_ = dds_create_topic_sertype(p.handle(), wire_topic.c_str(), &st, nullptr, nullptr, nullptr);
  if (handle_ < 0) {
    throw DdsError("cannot create raw topic '" + wire_topic + "' of type '" + wire_type + "': " +
                   dds_strretcode(handle_));
  }
}

RawReader::RawReader(const Participant& p, const RawTopic& topic, const Qos& q) {
  dds_qos_t* qos = make_qos(q);
  reader_ = dds_create_reader(p.handle(), topic.handle(), qos, nullptr);
  dds_delete_qos(qos);
  if (reader_ < 0) throw DdsError("cannot create a reader on '" + topic.name() + "': " + dds_strretcode(reader_));
  waitset_ = TACTILE_CYCLONE_CHECK(dds_create_waitset(p.handle()));
  condition_ = TACTILE_CYCLONE_CHECK(dds_create_readcondition(reader_, DDS_ANY_STATE));
  TACTILE_CYCLONE_CHECK(dds_waitset_attach(waitset_, condition_, 0));
  TACTILE_CYCLONE_CHECK(dds_set_status_mask(reader_, DDS_SUBSCRIPTION_MATCHED_STATUS | DDS_DATA_AVAILABLE_STATUS));
}

RawReader::~RawReader() {
  if (waitset_ > 0) dds_delete(waitset_);
  if (condition_ > 0) dds_delete(condition_);
  if (reader_ > 0) dds_delete(reader_);
}

std::vector<RawSample> RawReader::take(std::chrono::milliseconds timeout) {
  std::vector<RawSample> out;
  dds_attach_t triggered;
  const dds_return_t rc = dds_waitset_wait(waitset_, &triggered, 1, DDS_MSECS(timeout.count()));
  if (rc < 0) throw DdsError(std::string("waiting for data failed: ") + dds_strretcode(rc));
  constexpr int kBatch = 64;
  ddsi_serdata* data[kBatch];
  dds_sample_info_t info[kBatch];
  for (;;) {
    const dds_return_t n = dds_takecdr(reader_, data, kBatch, info, DDS_ANY_STATE);
    if (n < 0) throw DdsError(std::string("dds_takecdr failed: ") + dds_strretcode(n));
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    for (int i = 0; i < n; ++i) {
      if (info[i].valid_data) {
        RawSample s;
        s.payload.resize(ddsi_serdata_size(data[i]));
        ddsi_serdata_to_ser(data[i], 0, s.payload.size(), s.payload.data());
        s.source_timestamp_ns = info[i].source_timestamp;
        s.reception_timestamp_ns = now;
        s.publication_handle = info[i].publication_handle;
        out.push_back(std::move(s));
      }
      ddsi_serdata_unref(data[i]);
    }
    if (n < kBatch) break;
  }
  return out;
}

int RawReader::matched() const {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

RawWriter::RawWriter(const Participant& p, const RawTopic& topic, const Qos& q) {
  dds_qos_t* qos = make_qos(q);
  writer_ = dds_create_writer(p.handle(), topic.handle(), qos, nullptr);
  dds_delete_qos(qos);
  if (writer_ < 0) throw DdsError("cannot create a writer on '" + topic.name() + "': " + dds_strretcode(writer_));
}

RawWriter::~RawWriter() {
  if (writer_ > 0) dds_delete(writer_);
}

void RawWriter::write(std::span<const uint8_t> payload, std::optional<int64_t> source_timestamp_ns) {
  if (payload.size() < 4) {
    throw InvalidInput("a serialized sample needs at least its 4-byte encapsulation header, got " +
                       std::to_string(payload.size()) + " bytes");
  }
  detail::RawBuffer buf{payload.data(), static_cast<uint32_t>(payload.size())};
  const dds_return_t rc = source_timestamp_ns ? dds_write_ts(writer_, &buf, *source_timestamp_ns) : dds_write(writer_, &buf);
  if (rc < 0) throw DdsError(std::string("writing a raw sample failed: ") + dds_strretcode(rc));
}

int RawWriter::matched() const {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

}  // namespace tactile::rawdds
