#pragma once
// Who publishes and subscribes what on the domain, from DDS's builtin discovery topics (any vendor).
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "tactile/rawdds/rawdds.hpp"

namespace tactile::rawdds {

struct Endpoint {
  std::string key;  ///< endpoint GUID as hex
  std::string participant_key;
  std::string topic;  ///< wire topic name ("rt/...")
  std::string type;   ///< wire type name
  bool is_writer = false;
  Qos qos;
};

struct TopicInfo {
  std::string topic;  ///< wire topic name
  std::vector<std::string> types;  ///< more than one means a type mismatch on the domain
  int publishers = 0;
  int subscribers = 0;
  std::vector<Qos> publisher_qos;
};

/// Keeps an up-to-date view of the domain's endpoints (its own participant's endpoints excluded).
class Discovery {
 public:
  explicit Discovery(const Participant& p);
  ~Discovery();
  Discovery(const Discovery&) = delete;
  Discovery& operator=(const Discovery&) = delete;
  /// Processes discovery data that arrived, waiting up to timeout for some.
  void update(std::chrono::milliseconds timeout);
  std::vector<Endpoint> endpoints() const;
  /// Topics by wire name, sorted.
  std::vector<TopicInfo> topics() const;

 private:
  const Participant& participant_;
  std::string own_participant_;
  dds_entity_t pub_reader_ = 0;
  dds_entity_t sub_reader_ = 0;
  dds_entity_t waitset_ = 0;
  std::map<std::string, Endpoint> endpoints_;
};

/// A reader QoS that matches every writer in pubs and loses nothing they keep: reliable only if all are
/// reliable, transient local only if all are (what ros2 topic echo does).
Qos compatible_reader_qos(const std::vector<Qos>& pubs);

}  // namespace tactile::rawdds
