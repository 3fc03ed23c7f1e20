#pragma once
// The one place where IDL message types meet the plain types of the algorithms.
#include <opencv2/core.hpp>

#include "tactile/core/field.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dds/messages.hpp"

namespace tactile::dds {

builtin_interfaces::msg::Time to_msg(Stamp s);
Stamp from_msg(const builtin_interfaces::msg::Time& t);

/// Metadata a DisplacementField carries besides the field itself.
struct FieldMeta {
  std::string sensor;
  std::string frame_id;
  Stamp stamp;
  uint64_t frame_index = 0;
  uint32_t markers_tracked = 0;
  uint32_t markers_filled = 0;
  uint32_t markers_expected = 0;
};
tactile_msgs::msg::DisplacementField to_msg(const Field& f, const FieldMeta& meta);
/// The message must be valid (validate()); throws InvalidInput otherwise.
Field from_msg(const tactile_msgs::msg::DisplacementField& m);
FieldMeta meta_from_msg(const tactile_msgs::msg::DisplacementField& m);

/// Image message from a CV_8UC1 (mono8) or CV_8UC3 (bgr8) matrix; throws InvalidInput for other types.
sensor_msgs::msg::Image to_msg(const cv::Mat& image, Stamp stamp, const std::string& frame_id);
/// A matrix viewing (not copying) the message's pixels: CV_8UC1 for mono8, CV_8UC3 for bgr8/rgb8 (rgb8 is
/// returned converted to BGR in a new matrix), CV_8UC4 for bgra8/rgba8, CV_16UC1 for mono16.
/// Throws InvalidInput naming the problem for an invalid message.
cv::Mat view_image(const sensor_msgs::msg::Image& m);

}  // namespace tactile::dds
