#include "tactile/record/recorder.hpp"

#include <spdlog/spdlog.h>

#include "tactile/core/error.hpp"
#include "tactile/typesys/names.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile/typesys/schema.hpp"

namespace tactile::record {

bool Selection::matches(const std::string& ros_topic, bool is_ros) const {
  if (!is_ros && !include_hidden) return false;
  if (!exclude_regex.empty() && std::regex_match(ros_topic, std::regex(exclude_regex))) return false;
  bool chosen = !topics.empty() || !include_regex.empty();
  if (all || !chosen) return true;
  for (const auto& t : topics) {
    std::string n = t;
    if (is_ros && t.rfind('/', 0) != 0) n.insert(n.begin(), '/');
    if (n == ros_topic) return true;
  }
  return !include_regex.empty() && std::regex_match(ros_topic, std::regex(include_regex));
}

void Selection::validate() const {
  for (const auto* r : {&include_regex, &exclude_regex}) {
    try {
      if (!r->empty()) std::regex re(*r);
    } catch (const std::regex_error& e) {
      throw InvalidInput("bad regular expression '" + *r + "': " + e.what());
    }
  }
}

Recorder::Recorder(Bus& bus, RecorderOptions options)
    : bus_(bus), opt_(std::move(options)), writer_((opt_.selection.validate(), opt_.output), opt_.writer, opt_.split) {}

Recorder::~Recorder() {
  try {
    stop();
  } catch (const std::exception& e) {
    spdlog::error("recorder: stopping failed: {}", e.what());
  }
}

void Recorder::poll(std::chrono::milliseconds timeout) {
  auto found = bus_.discover(timeout);
  for (auto& t : found) {
    std::lock_guard lock(mu_);
    if (stopped_ || subscribed_.count(t.wire_topic)) continue;
    std::string topic = mcap::ros_topic_from_wire(t.wire_topic);
    bool is_ros = t.wire_topic.rfind("rt/", 0) == 0;
    if (!opt_.selection.matches(topic, is_ros)) continue;
    auto e = std::make_unique<Entry>();
    e->stats.topic = topic;
    mcap::Schema schema;
    const typesys::StructType* type = typesys::TypeRegistry::builtin().find(t.wire_type);
    if (type) {
      schema = {0, type->ros_name(), "ros2msg", typesys::ros2msg_schema(*type)};
      e->stats.has_schema = true;
    } else {
      std::string name = t.wire_type;
      try {
        name = typesys::to_ros_name(t.wire_type);
      } catch (const InvalidInput&) {
      }
      // No definition known: the channel still records the bytes; readers see "no schema available".
      schema = {0, name, "", ""};
      spdlog::warn("recording {} of unknown type {} without a schema", topic, t.wire_type);
    }
    e->stats.type = schema.name;
    uint16_t sid = writer_.add_schema(schema);
    mcap::KeyValues md{{"offered_qos_profiles", mcap::qos_profiles_yaml(t.publishers)}};
    e->channel = writer_.add_channel(mcap::Channel{0, sid, topic, "cdr", md});
    Entry* raw = e.get();
    subscribed_[t.wire_topic] = std::move(e);
    spdlog::info("recording {} [{}]", topic, raw->stats.type);
    bus_.subscribe(t, [this, raw](BusSample&& s) {
      writer_.write(raw->channel, static_cast<uint64_t>(s.reception_timestamp_ns),
                    static_cast<uint64_t>(s.source_timestamp_ns), s.payload.data(), s.payload.size());
      messages_++;
      bytes_ += s.payload.size();
      std::lock_guard l(mu_);
      raw->stats.messages++;
      raw->stats.bytes += s.payload.size();
    });
  }
}

void Recorder::stop() {
  {
    std::lock_guard lock(mu_);
    if (stopped_) return;
    stopped_ = true;
  }
  bus_.stop();
  writer_.close();
}

std::vector<TopicStats> Recorder::topics() const {
  std::lock_guard lock(mu_);
  std::vector<TopicStats> v;
  for (const auto& [k, e] : subscribed_) v.push_back(e->stats);
  return v;
}

mcap::WriterStats Recorder::writer_stats() const { return writer_.stats(); }
std::vector<std::string> Recorder::files() const { return writer_.files(); }

}  // namespace tactile::record
