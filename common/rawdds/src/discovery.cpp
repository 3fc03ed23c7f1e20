#include "tactile/rawdds/discovery.hpp"

#include <algorithm>
#include <cstdio>

namespace tactile::rawdds {
namespace {

std::string hex(const dds_guid_t& g) {
  std::string s;
  char b[3];
  for (unsigned char c : g.v) {
    std::snprintf(b, sizeof b, "%02x", c);
    s += b;
  }
  return s;
}

void drain(dds_entity_t reader, bool is_writer, std::map<std::string, Endpoint>& out, const std::string& own) {
  constexpr int kBatch = 32;
  void* samples[kBatch] = {};
  dds_sample_info_t info[kBatch];
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, info, kBatch, kBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      const std::string key = hex(ep->key);
      if (info[i].instance_state != DDS_IST_ALIVE) {
        out.erase(key);
        continue;
      }
      if (!info[i].valid_data) continue;
      Endpoint e;
      e.key = key;
      e.participant_key = hex(ep->participant_key);
      if (e.participant_key == own) continue;
      e.topic = ep->topic_name ? ep->topic_name : "";
      e.type = ep->type_name ? ep->type_name : "";
      e.is_writer = is_writer;
      e.qos = read_qos(ep->qos);
      out[key] = std::move(e);
    }
    dds_return_loan(reader, samples, n);
    if (n < kBatch) break;
  }
}

}  // namespace

Discovery::Discovery(const Participant& p) : participant_(p) {
  dds_guid_t guid;
  TACTILE_CYCLONE_CHECK(dds_get_guid(p.handle(), &guid));
  own_participant_ = hex(guid);
  pub_reader_ = TACTILE_CYCLONE_CHECK(dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  sub_reader_ = TACTILE_CYCLONE_CHECK(dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr));
  waitset_ = TACTILE_CYCLONE_CHECK(dds_create_waitset(p.handle()));
  TACTILE_CYCLONE_CHECK(dds_set_status_mask(pub_reader_, DDS_DATA_AVAILABLE_STATUS));
  TACTILE_CYCLONE_CHECK(dds_set_status_mask(sub_reader_, DDS_DATA_AVAILABLE_STATUS));
  TACTILE_CYCLONE_CHECK(dds_waitset_attach(waitset_, pub_reader_, 1));
  TACTILE_CYCLONE_CHECK(dds_waitset_attach(waitset_, sub_reader_, 2));
}

Discovery::~Discovery() {
  dds_delete(waitset_);
  dds_delete(pub_reader_);
  dds_delete(sub_reader_);
}

void Discovery::update(std::chrono::milliseconds timeout) {
  dds_attach_t t[2];
  dds_waitset_wait(waitset_, t, 2, DDS_MSECS(timeout.count()));
  drain(pub_reader_, true, endpoints_, own_participant_);
  drain(sub_reader_, false, endpoints_, own_participant_);
}

std::vector<Endpoint> Discovery::endpoints() const {
  std::vector<Endpoint> v;
  for (auto& [k, e] : endpoints_) v.push_back(e);
  return v;
}

std::vector<TopicInfo> Discovery::topics() const {
  std::map<std::string, TopicInfo> by_name;
  for (auto& [k, e] : endpoints_) {
    if (e.topic.rfind("DCPS", 0) == 0) continue;
    TopicInfo& t = by_name[e.topic];
    t.topic = e.topic;
    if (std::find(t.types.begin(), t.types.end(), e.type) == t.types.end()) t.types.push_back(e.type);
    if (e.is_writer) {
      ++t.publishers;
      t.publisher_qos.push_back(e.qos);
    } else {
      ++t.subscribers;
    }
  }
  std::vector<TopicInfo> v;
  for (auto& [k, t] : by_name) v.push_back(t);
  return v;
}

Qos compatible_reader_qos(const std::vector<Qos>& pubs) {
  Qos q{true, true, 10};
  if (pubs.empty()) return Qos{true, false, 10};
  for (const auto& p : pubs) {
    q.reliable = q.reliable && p.reliable;
    q.transient_local = q.transient_local && p.transient_local;
    q.depth = std::max(q.depth, p.depth);
  }
  return q;
}

}  // namespace tactile::rawdds
