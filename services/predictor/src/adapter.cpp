#include "adapter.hpp"

#include "tactile/core/time.hpp"
#include "tactile/dds/convert.hpp"

namespace tactile::services::detail {

tactile_msgs::msg::PredictedFields to_predicted_msg(const inference::ForecastResult& r, int64_t newest_ns,
                                                    const std::string& sensor, const std::string& frame_id,
                                                    const std::string& model_name) {
  tactile_msgs::msg::PredictedFields m;
  m.header().stamp(dds::to_msg(from_nanoseconds(newest_ns)));
  m.header().frame_id(frame_id);
  m.sensor(sensor);
  const int rows = r.predicted.empty() ? 0 : r.predicted.front().rows;
  const int cols = r.predicted.empty() ? 0 : r.predicted.front().cols;
  m.rows(static_cast<uint32_t>(rows));
  m.cols(static_cast<uint32_t>(cols));
  m.horizons(static_cast<uint32_t>(r.predicted.size()));
  for (int64_t t : r.stamps_ns) m.stamps().push_back(dds::to_msg(from_nanoseconds(t)));
  m.dx().reserve(r.predicted.size() * static_cast<size_t>(rows) * static_cast<size_t>(cols));
  m.dy().reserve(m.dx().capacity());
  for (const Field& f : r.predicted) {
    m.dx().insert(m.dx().end(), f.dx.begin(), f.dx.end());
    m.dy().insert(m.dy().end(), f.dy.begin(), f.dy.end());
  }
  m.model_name(model_name);
  return m;
}

tactile_msgs::msg::ContactForecast to_forecast_msg(const inference::ForecastResult& r, int64_t newest_ns,
                                                   const std::string& sensor, const std::string& frame_id,
                                                   const std::string& model_name) {
  tactile_msgs::msg::ContactForecast m;
  m.header().stamp(dds::to_msg(from_nanoseconds(newest_ns)));
  m.header().frame_id(frame_id);
  m.sensor(sensor);
  m.horizons(static_cast<uint32_t>(r.classes.size()));
  for (size_t h = 0; h < r.classes.size(); ++h) {
    m.stamps().push_back(dds::to_msg(from_nanoseconds(r.stamps_ns[h])));
    m.class_ids().push_back(static_cast<uint8_t>(r.classes[h]));
    m.probabilities().insert(m.probabilities().end(), r.probabilities[h].begin(), r.probabilities[h].end());
  }
  m.model_name(model_name);
  return m;
}

}  // namespace tactile::services::detail
