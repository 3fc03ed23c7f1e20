#include "adapter.hpp"

#include "tactile/core/time.hpp"
#include "tactile/dds/convert.hpp"

namespace tactile::services::detail {

tactile_msgs::msg::ContactEvent to_event_msg(const inference::Decision& d, const std::string& sensor,
                                             const std::string& frame_id, const std::string& model_name) {
  tactile_msgs::msg::ContactEvent m;
  m.header().stamp(dds::to_msg(from_nanoseconds(d.window_end_ns)));
  m.header().frame_id(frame_id);
  m.sensor(sensor);
  m.class_id(static_cast<uint8_t>(d.event));
  m.class_name(std::string(event_name(d.event)));
  for (size_t c = 0; c < d.probabilities.size(); ++c) m.probabilities()[c] = d.probabilities[c];
  m.window_start(dds::to_msg(from_nanoseconds(d.window_start_ns)));
  m.window_end(dds::to_msg(from_nanoseconds(d.window_end_ns)));
  m.model_name(model_name);
  return m;
}

}  // namespace tactile::services::detail
