#include "tactile/dds/generic.hpp"

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastrtps/rtps/common/SerializedPayload.h>

#include <atomic>
#include <cstring>
#include <map>

#include "tactile/dds/messages.hpp"

namespace tactile::dds {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

using Factory = std::function<fdds::TopicDataType*()>;

template <class T>
std::pair<std::string, Factory> entry() {
  return {MessageTraits<T>::ros_name, [] { return new ZeroPadded<typename MessageTraits<T>::PubSubType>(); }};
}

const std::map<std::string, Factory>& factories() {
  static const std::map<std::string, Factory> table = {
      entry<builtin_interfaces::msg::Time>(),          entry<std_msgs::msg::Header>(),
      entry<sensor_msgs::msg::Image>(),                entry<sensor_msgs::msg::CompressedImage>(),
      entry<tactile_msgs::msg::Counter>(),             entry<tactile_msgs::msg::DisplacementField>(),
      entry<tactile_msgs::msg::ContactEvent>(),        entry<tactile_msgs::msg::PredictedFields>(),
      entry<tactile_msgs::msg::ContactForecast>(),     entry<tactile_msgs::msg::GripperCommand>(),
      entry<tactile_msgs::msg::GripperState>(),        entry<tactile_msgs::msg::ContactState>(),
      entry<tactile_msgs::msg::Diagnostics>(),         entry<tactile_msgs::msg::Command>(),
      entry<tactile_msgs::msg::OrchestratorState>(),
  };
  return table;
}

// A sample of a type-erased TopicDataType, deleted by the type that made it.
struct Data {
  fdds::TopicDataType* type;
  void* ptr;
  explicit Data(fdds::TopicDataType* t) : type(t), ptr(t->createData()) {}
  ~Data() { type->deleteData(ptr); }
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;
};

}  // namespace

std::unique_ptr<fdds::TopicDataType> make_topic_data_type(const std::string& ros_type) {
  auto it = factories().find(ros_type);
  if (it == factories().end()) {
    throw InvalidInput("'" + ros_type + "' is not a message type of this project (see tactile/dds/messages.hpp)");
  }
  return std::unique_ptr<fdds::TopicDataType>(it->second());
}

std::vector<std::string> generic_types() {
  std::vector<std::string> v;
  for (const auto& [k, f] : factories()) v.push_back(k);
  return v;
}

struct GenericWriter::Impl : fdds::DataWriterListener {
  std::shared_ptr<ParticipantCore> core;
  fdds::TopicDataType* type = nullptr;  // owned by the TypeSupport registered with the participant
  fdds::TypeSupport support;
  fdds::DataWriter* writer = nullptr;
  std::atomic<int> matched{0};
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched.store(s.current_count);
  }
};

GenericWriter::GenericWriter(Participant& p, const std::string& topic, const std::string& ros_type, const QosSpec& q)
    : impl_(std::make_unique<Impl>()) {
  impl_->core = p.core();
  impl_->support = fdds::TypeSupport(make_topic_data_type(ros_type).release());
  impl_->type = impl_->support.get();
  auto* t = p.topic(topic, impl_->support);
  impl_->writer = impl_->core->publisher->create_datawriter(t, writer_qos(*impl_->core->publisher, q), impl_.get(),
                                                            fdds::StatusMask::publication_matched());
  if (impl_->writer == nullptr) throw DdsError("cannot create a writer on '" + topic + "'");
}

GenericWriter::~GenericWriter() {
  std::lock_guard<std::mutex> lock(impl_->core->mutex);
  impl_->core->publisher->delete_datawriter(impl_->writer);
}

void GenericWriter::write(std::span<const uint8_t> serialized) {
  SerializedPayload_t payload(static_cast<uint32_t>(serialized.size()));
  std::memcpy(payload.data, serialized.data(), serialized.size());
  payload.length = static_cast<uint32_t>(serialized.size());
  Data data(impl_->type);
  bool ok = false;
  try {
    ok = impl_->type->deserialize(&payload, data.ptr);
  } catch (const std::exception& e) {
    throw InvalidInput(std::string("bytes are not a valid ") + impl_->type->getName() + ": " + e.what());
  }
  if (!ok) throw InvalidInput(std::string("bytes are not a valid ") + impl_->type->getName());
  if (!impl_->writer->write(data.ptr)) throw DdsError(std::string("writing a ") + impl_->type->getName() + " failed");
}

int GenericWriter::matched() const { return impl_->matched.load(); }

bool GenericWriter::wait_for_acks(std::chrono::milliseconds timeout) {
  eprosima::fastrtps::Duration_t d(static_cast<int32_t>(timeout.count() / 1000),
                                   static_cast<uint32_t>((timeout.count() % 1000) * 1'000'000));
  return impl_->writer->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
}

std::string GenericWriter::wire_type() const { return impl_->type->getName(); }

struct GenericReader::Impl : fdds::DataReaderListener {
  std::shared_ptr<ParticipantCore> core;
  fdds::TopicDataType* type = nullptr;
  fdds::TypeSupport support;
  fdds::DataReader* reader = nullptr;
  Callback callback;
  std::atomic<int> matched{0};
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched.store(s.current_count);
  }
  void on_data_available(fdds::DataReader* r) override {
    Data data(type);
    fdds::SampleInfo info;
    while (r->take_next_sample(data.ptr, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const uint32_t size = type->getSerializedSizeProvider(data.ptr)();
      SerializedPayload_t payload(size);
      if (!type->serialize(data.ptr, &payload)) continue;
      std::vector<uint8_t> bytes(payload.data, payload.data + payload.length);
      callback(std::move(bytes), info.source_timestamp.to_ns());
    }
  }
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
};

GenericReader::GenericReader(Participant& p, const std::string& topic, const std::string& ros_type, const QosSpec& q,
                             Callback cb)
    : impl_(std::make_unique<Impl>()) {
  impl_->core = p.core();
  impl_->support = fdds::TypeSupport(make_topic_data_type(ros_type).release());
  impl_->type = impl_->support.get();
  impl_->callback = std::move(cb);
  auto* t = p.topic(topic, impl_->support);
  impl_->reader = impl_->core->subscriber->create_datareader(
      t, reader_qos(*impl_->core->subscriber, q), impl_.get(),
      fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
  if (impl_->reader == nullptr) throw DdsError("cannot create a reader on '" + topic + "'");
}

GenericReader::~GenericReader() {
  impl_->reader->set_listener(nullptr);
  std::lock_guard<std::mutex> lock(impl_->core->mutex);
  impl_->core->subscriber->delete_datareader(impl_->reader);
}

int GenericReader::matched() const { return impl_->matched.load(); }

}  // namespace tactile::dds
