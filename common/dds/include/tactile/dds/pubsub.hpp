#pragma once
// Typed publishers and subscribers with RAII, for every message type of messages.hpp.
//
//   tactile::dds::Participant p({.name = "classifier"});
//   tactile::dds::Publisher<tactile_msgs::msg::ContactEvent> pub(p, "tactile/left/events", qos(QosPreset::Reliable));
//   tactile::dds::Subscriber<tactile_msgs::msg::DisplacementField> sub(p, "tactile/left/displacement",
//       qos(QosPreset::Sensor), [](const auto& msg, const ReceiveInfo& info) { ... });
//
// A Subscriber validates each sample (validate.hpp) before the callback sees it: invalid samples are dropped,
// counted in its StreamStats and logged at most once per second. Callbacks run on a Fast DDS thread, one at a
// time per subscriber; they must not block for long.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "tactile/core/log.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dds/messages.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/dds/stats.hpp"
#include "tactile/dds/validate.hpp"

namespace tactile::dds {

struct ReceiveInfo {
  int64_t source_timestamp_ns = 0;     ///< the writer's source timestamp
  int64_t reception_timestamp_ns = 0;  ///< when this process received it
};

template <class T>
eprosima::fastdds::dds::TypeSupport type_support() {
  return eprosima::fastdds::dds::TypeSupport(new ZeroPadded<typename MessageTraits<T>::PubSubType>());
}

template <class T>
class Publisher {
 public:
  Publisher(Participant& participant, std::string topic, const QosSpec& q)
      : core_(participant.core()), topic_name_(std::move(topic)) {
    auto* t = participant.topic(topic_name_, type_support<T>());
    writer_ = core_->publisher->create_datawriter(t, writer_qos(*core_->publisher, q), &listener_,
                                                  eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw DdsError("cannot create a writer on '" + topic_name_ + "'");
  }
  ~Publisher() {
    std::lock_guard<std::mutex> lock(core_->mutex);
    core_->publisher->delete_datawriter(writer_);
  }
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// Publishes one sample; false (and a rate-limited log line) if the middleware refused it.
  bool publish(const T& msg) {
    if (writer_->write(const_cast<T*>(&msg))) {
      stats_.published();
      return true;
    }
    if (limiter_.allow()) spdlog::warn("write on '{}' failed", topic_name_);
    return false;
  }
  /// Number of matched subscriptions.
  int matched() const { return listener_.matched.load(); }
  const std::string& topic() const { return topic_name_; }
  StreamStats& stats() { return stats_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    std::atomic<int> matched{0};
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      matched.store(s.current_count);
    }
  };
  std::shared_ptr<ParticipantCore> core_;
  std::string topic_name_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  StreamStats stats_;
  log::RateLimiter limiter_;
};

template <class T>
class Subscriber {
 public:
  using Callback = std::function<void(const T&, const ReceiveInfo&)>;

  Subscriber(Participant& participant, std::string topic, const QosSpec& q, Callback callback)
      : core_(participant.core()), topic_name_(std::move(topic)), listener_(this), callback_(std::move(callback)) {
    auto* t = participant.topic(topic_name_, type_support<T>());
    reader_ = core_->subscriber->create_datareader(
        t, reader_qos(*core_->subscriber, q), &listener_,
        eprosima::fastdds::dds::StatusMask::data_available() << eprosima::fastdds::dds::StatusMask::subscription_matched());
    if (reader_ == nullptr) throw DdsError("cannot create a reader on '" + topic_name_ + "'");
  }
  ~Subscriber() {
    // Deleting the reader first guarantees no callback runs on a destroyed object.
    reader_->set_listener(nullptr);
    std::lock_guard<std::mutex> lock(core_->mutex);
    core_->subscriber->delete_datareader(reader_);
  }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  int matched() const { return listener_.matched.load(); }
  const std::string& topic() const { return topic_name_; }
  StreamStats& stats() { return stats_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    explicit Listener(Subscriber* s) : self(s) {}
    Subscriber* self;
    std::atomic<int> matched{0};
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      matched.store(s.current_count);
    }
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override { self->drain(reader); }
  };

  void drain(eprosima::fastdds::dds::DataReader* reader) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      stats_.received();
      if (auto why = validate(sample_)) {
        stats_.rejected(reason_key(*why));
        if (limiter_.allow()) {
          spdlog::warn("dropped an invalid message on '{}': {} ({} more dropped since the last report)", topic_name_,
                       *why, limiter_.suppressed());
        }
        continue;
      }
      ReceiveInfo ri;
      ri.source_timestamp_ns = info.source_timestamp.to_ns();
      ri.reception_timestamp_ns = info.reception_timestamp.to_ns();
      try {
        callback_(sample_, ri);
      } catch (const std::exception& e) {
        // A failing callback must not take the DDS thread down with it.
        stats_.rejected("callback_error");
        if (limiter_.allow()) spdlog::error("handling a message on '{}' failed: {}", topic_name_, e.what());
      }
    }
  }
  static std::string reason_key(const std::string& why) { return why.substr(0, why.find(' ')); }

  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  std::shared_ptr<ParticipantCore> core_;
  std::string topic_name_;
  Listener listener_;
  Callback callback_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  T sample_;
  StreamStats stats_;
  log::RateLimiter limiter_;
};

}  // namespace tactile::dds
