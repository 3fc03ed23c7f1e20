#pragma once
// Invariants of every received message. A message that breaks one is dropped by Subscriber<T>, counted
// (InputStats, published in Diagnostics) and logged at most once per second; it never reaches a service.
// Each function returns nullopt when the message is valid, else a short reason ("dx has 899 values, rows*cols
// is 900") that names the field.
#include <optional>
#include <string>

#include "tactile/dds/messages.hpp"

namespace tactile::dds {

using Invalid = std::optional<std::string>;

Invalid validate(const builtin_interfaces::msg::Time& m);
Invalid validate(const std_msgs::msg::Header& m);
Invalid validate(const sensor_msgs::msg::Image& m);
Invalid validate(const sensor_msgs::msg::CompressedImage& m);
Invalid validate(const tactile_msgs::msg::Counter& m);
Invalid validate(const tactile_msgs::msg::DisplacementField& m);
Invalid validate(const tactile_msgs::msg::ContactEvent& m);
Invalid validate(const tactile_msgs::msg::PredictedFields& m);
Invalid validate(const tactile_msgs::msg::ContactForecast& m);
Invalid validate(const tactile_msgs::msg::GripperCommand& m);
Invalid validate(const tactile_msgs::msg::GripperState& m);
Invalid validate(const tactile_msgs::msg::ContactState& m);
Invalid validate(const tactile_msgs::msg::Diagnostics& m);
Invalid validate(const tactile_msgs::msg::Command& m);
Invalid validate(const tactile_msgs::msg::OrchestratorState& m);

/// Bytes per pixel of a sensor_msgs/Image encoding this project reads (mono8, bgr8, rgb8, bgra8, rgba8,
/// mono16); 0 for any other.
int bytes_per_pixel(const std::string& encoding);

}  // namespace tactile::dds
