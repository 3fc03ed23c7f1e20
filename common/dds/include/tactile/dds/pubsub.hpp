#pragma once
// Typed publishers and subscribers with RAII, for every message type of messages.hpp.
//
//   tactile::dds::Participant p({.name = "classifier"});
//   tactile::dds::Publisher<tactile_msgs::msg::ContactEvent> pub(p, "tactile/left/events", qos(QosPreset::Reliable));
//   tactile::dds::Subscriber<tactile_msgs::msg::DisplacementField> sub(p, "tactile/left/displacement",
//       qos(QosPreset::Sensor), [](const auto& msg, const ReceiveInfo& info) { ... });
//
// A Subscriber validates each sample (validate.hpp) before the callback sees it: invalid samples are dropped,
// counted in its StreamStats and logged at most once per second. Callbacks run one at a time per subscriber:
// by default on the Fast DDS thread that received the sample, which receives for every reader of the
// participant on that transport (keep them short); with Delivery::OwnThread on a thread of the subscriber's
// own, so a slow callback (a tracker on camera images) delays neither the transport nor other subscribers.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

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

/// Where a Subscriber runs its callback.
enum class Delivery {
  /// On Fast DDS's receive thread. While it runs, nothing else arrives on that transport for any reader of the
  /// participant: for callbacks that take microseconds.
  Listener,
  /// On a thread of the subscriber: the receive thread only stores the sample in the reader's history (keep
  /// last N: a callback slower than the input loses the oldest samples, not fragments of the others).
  OwnThread,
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

  Subscriber(Participant& participant, std::string topic, const QosSpec& q, Callback callback,
             Delivery delivery = Delivery::Listener)
      : core_(participant.core()),
        topic_name_(std::move(topic)),
        listener_(this),
        callback_(std::move(callback)),
        delivery_(delivery) {
    auto* t = participant.topic(topic_name_, type_support<T>());
    reader_ = core_->subscriber->create_datareader(t, reader_qos(*core_->subscriber, q), &listener_,
                                                   eprosima::fastdds::dds::StatusMask::data_available()
                                                       << eprosima::fastdds::dds::StatusMask::subscription_matched()
                                                       << eprosima::fastdds::dds::StatusMask::sample_lost());
    if (reader_ == nullptr) throw DdsError("cannot create a reader on '" + topic_name_ + "'");
    if (delivery_ == Delivery::OwnThread) worker_ = std::thread([this] { work(); });
  }
  ~Subscriber() {
    // No callback may run on a destroyed object: detach the listener, end the worker, then delete the reader.
    reader_->set_listener(nullptr);
    if (worker_.joinable()) {
      {
        std::lock_guard<std::mutex> lock(wake_mutex_);
        stop_ = true;
      }
      wake_.notify_one();
      worker_.join();
    }
    std::lock_guard<std::mutex> lock(core_->mutex);
    core_->subscriber->delete_datareader(reader_);
  }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  int matched() const { return listener_.matched.load(); }
  const std::string& topic() const { return topic_name_; }
  StreamStats& stats() { return stats_; }
  /// The Fast DDS reader, for its statuses (sample lost, sample rejected) in tools and tests.
  eprosima::fastdds::dds::DataReader* reader() const { return reader_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    explicit Listener(Subscriber* s) : self(s) {}
    Subscriber* self;
    std::atomic<int> matched{0};
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      matched.store(s.current_count);
    }
    void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                        const eprosima::fastdds::dds::SampleLostStatus& s) override {
      if (s.total_count_change > 0) self->stats_.lost(static_cast<uint64_t>(s.total_count_change));
    }
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      if (self->delivery_ == Delivery::Listener) {
        self->drain(reader);
      } else {
        {
          std::lock_guard<std::mutex> lock(self->wake_mutex_);
          self->pending_ = true;
        }
        self->wake_.notify_one();
      }
    }
  };

  /// Delivery::OwnThread: takes and handles what the reader holds whenever the listener says data arrived
  /// (and every 200 ms regardless, should a notification ever be missed).
  void work() {
    std::unique_lock<std::mutex> lock(wake_mutex_);
    while (!stop_) {
      wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return pending_ || stop_; });
      if (stop_) break;
      pending_ = false;  // cleared before taking: data arriving during drain() sets it again
      lock.unlock();
      drain(reader_);
      lock.lock();
    }
  }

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
  const Delivery delivery_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool pending_ = false;
  bool stop_ = false;
  std::thread worker_;
  T sample_;
  StreamStats stats_;
  log::RateLimiter limiter_;
};

}  // namespace tactile::dds
