// The recorder's Bus on Cyclone DDS raw samples (tactile::rawdds).
#include <spdlog/spdlog.h>

#include <atomic>
#include <map>
#include <set>
#include <thread>

#include "tactile/rawdds/discovery.hpp"
#include "tactile/rawdds/rawdds.hpp"
#include "tactile/record/recorder.hpp"

namespace tactile::record {

namespace {

mcap::Ros2Qos to_ros2(const rawdds::Qos& q) {
  return mcap::Ros2Qos{1, q.depth, q.reliable ? 1 : 2, q.transient_local ? 1 : 2};
}

class CycloneBus final : public Bus {
 public:
  explicit CycloneBus(std::optional<int> domain) : participant_(domain), discovery_(participant_) {}
  ~CycloneBus() override { stop(); }

  std::vector<BusTopic> discover(std::chrono::milliseconds timeout) override {
    discovery_.update(timeout);
    std::vector<BusTopic> out;
    for (const auto& t : discovery_.topics()) {
      if (t.publishers == 0 || t.types.empty()) continue;
      if (t.types.size() > 1) {
        if (warned_.insert(t.topic).second)
          spdlog::warn("topic {} has {} types on the domain: not recorded", t.topic, t.types.size());
        continue;
      }
      BusTopic b{t.topic, t.types[0], {}};
      for (const auto& q : t.publisher_qos) b.publishers.push_back(to_ros2(q));
      pub_qos_[t.topic] = t.publisher_qos;
      out.push_back(std::move(b));
    }
    return out;
  }

  void subscribe(const BusTopic& t, std::function<void(BusSample&&)> on_sample) override {
    auto sub = std::make_unique<Sub>();
    sub->topic = std::make_unique<rawdds::RawTopic>(participant_, t.wire_topic, t.wire_type);
    rawdds::Qos q = rawdds::compatible_reader_qos(pub_qos_[t.wire_topic]);
    q.depth = std::max(q.depth, 64);  // room for bursts between takes
    sub->reader = std::make_unique<rawdds::RawReader>(participant_, *sub->topic, q);
    Sub* s = sub.get();
    s->thread = std::thread([this, s, cb = std::move(on_sample)] {
      while (!stopping_.load()) {
        try {
          for (auto& r : s->reader->take(std::chrono::milliseconds(50))) {
            cb(BusSample{std::move(r.payload), r.source_timestamp_ns, r.reception_timestamp_ns});
          }
        } catch (const std::exception& e) {
          spdlog::error("recorder: {} : {}", s->topic->name(), e.what());
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      }
    });
    subs_.push_back(std::move(sub));
  }

  void stop() override {
    stopping_.store(true);
    for (auto& s : subs_) {
      if (s->thread.joinable()) s->thread.join();
    }
    subs_.clear();
  }

 private:
  struct Sub {
    std::unique_ptr<rawdds::RawTopic> topic;
    std::unique_ptr<rawdds::RawReader> reader;
    std::thread thread;
  };
  rawdds::Participant participant_;
  rawdds::Discovery discovery_;
  std::map<std::string, std::vector<rawdds::Qos>> pub_qos_;
  std::set<std::string> warned_;
  std::vector<std::unique_ptr<Sub>> subs_;
  std::atomic<bool> stopping_{false};
};

}  // namespace

std::unique_ptr<Bus> make_cyclone_bus(std::optional<int> domain) { return std::make_unique<CycloneBus>(domain); }

}  // namespace tactile::record
