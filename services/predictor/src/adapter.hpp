#pragma once
// The predictor service's one adapter between plain inference types and IDL messages.
#include <string>

#include "tactile/dds/messages.hpp"
#include "tactile/inference/forecast.hpp"

namespace tactile::services::detail {

/// newest_ns: stamp of the newest observed field (the header stamp of both messages).
tactile_msgs::msg::PredictedFields to_predicted_msg(const inference::ForecastResult& r, int64_t newest_ns,
                                                    const std::string& sensor, const std::string& frame_id,
                                                    const std::string& model_name);
/// Requires r.classes (a forecast made with a classifier).
tactile_msgs::msg::ContactForecast to_forecast_msg(const inference::ForecastResult& r, int64_t newest_ns,
                                                   const std::string& sensor, const std::string& frame_id,
                                                   const std::string& model_name);

}  // namespace tactile::services::detail
