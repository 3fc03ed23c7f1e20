#include "tactile/dds/convert.hpp"

#include <opencv2/core.hpp>

#include "tactile/core/error.hpp"
#include "tactile/dds/validate.hpp"

namespace tactile::dds {

builtin_interfaces::msg::Time to_msg(Stamp s) {
  builtin_interfaces::msg::Time t;
  t.sec(s.sec);
  t.nanosec(s.nanosec);
  return t;
}

Stamp from_msg(const builtin_interfaces::msg::Time& t) { return Stamp{t.sec(), t.nanosec()}; }

tactile_msgs::msg::DisplacementField to_msg(const Field& f, const FieldMeta& meta) {
  tactile_msgs::msg::DisplacementField m;
  m.header().stamp(to_msg(meta.stamp));
  m.header().frame_id(meta.frame_id);
  m.sensor(meta.sensor);
  m.frame_index(meta.frame_index);
  m.rows(static_cast<uint32_t>(f.rows));
  m.cols(static_cast<uint32_t>(f.cols));
  m.grid_x_min(f.bounds.x_min);
  m.grid_x_max(f.bounds.x_max);
  m.grid_y_min(f.bounds.y_min);
  m.grid_y_max(f.bounds.y_max);
  m.dx(f.dx);
  m.dy(f.dy);
  m.markers_tracked(meta.markers_tracked);
  m.markers_filled(meta.markers_filled);
  m.markers_expected(meta.markers_expected);
  return m;
}

Field from_msg(const tactile_msgs::msg::DisplacementField& m) {
  if (auto why = validate(m)) throw InvalidInput("invalid DisplacementField: " + *why);
  Field f;
  f.rows = static_cast<int>(m.rows());
  f.cols = static_cast<int>(m.cols());
  f.dx = m.dx();
  f.dy = m.dy();
  f.bounds = GridBounds{m.grid_x_min(), m.grid_x_max(), m.grid_y_min(), m.grid_y_max()};
  return f;
}

FieldMeta meta_from_msg(const tactile_msgs::msg::DisplacementField& m) {
  FieldMeta meta;
  meta.sensor = m.sensor();
  meta.frame_id = m.header().frame_id();
  meta.stamp = from_msg(m.header().stamp());
  meta.frame_index = m.frame_index();
  meta.markers_tracked = m.markers_tracked();
  meta.markers_filled = m.markers_filled();
  meta.markers_expected = m.markers_expected();
  return meta;
}

sensor_msgs::msg::Image to_msg(const cv::Mat& image, Stamp stamp, const std::string& frame_id) {
  sensor_msgs::msg::Image m;
  if (image.empty()) throw InvalidInput("cannot publish an empty image");
  if (image.type() == CV_8UC1) {
    m.encoding("mono8");
  } else if (image.type() == CV_8UC3) {
    m.encoding("bgr8");
  } else {
    throw InvalidInput("image type " + std::to_string(image.type()) + " is not CV_8UC1 (mono8) or CV_8UC3 (bgr8)");
  }
  m.header().stamp(to_msg(stamp));
  m.header().frame_id(frame_id);
  m.width(static_cast<uint32_t>(image.cols));
  m.height(static_cast<uint32_t>(image.rows));
  m.is_bigendian(0);
  const size_t row_bytes = static_cast<size_t>(image.cols) * image.elemSize();
  m.step(static_cast<uint32_t>(row_bytes));
  m.data().resize(row_bytes * static_cast<size_t>(image.rows));
  if (image.isContinuous()) {
    std::memcpy(m.data().data(), image.data, m.data().size());
  } else {
    for (int r = 0; r < image.rows; ++r) std::memcpy(m.data().data() + row_bytes * r, image.ptr(r), row_bytes);
  }
  return m;
}

cv::Mat view_image(const sensor_msgs::msg::Image& m) {
  if (auto why = validate(m)) throw InvalidInput("invalid Image: " + *why);
  auto* data = const_cast<uint8_t*>(m.data().data());
  const int w = static_cast<int>(m.width()), h = static_cast<int>(m.height());
  const std::string& e = m.encoding();
  if (e == "mono8" || e == "8UC1") return cv::Mat(h, w, CV_8UC1, data, m.step());
  if (e == "bgr8" || e == "8UC3") return cv::Mat(h, w, CV_8UC3, data, m.step());
  if (e == "bgra8" || e == "8UC4" || e == "rgba8") return cv::Mat(h, w, CV_8UC4, data, m.step());
  if (e == "mono16" || e == "16UC1") return cv::Mat(h, w, CV_16UC1, data, m.step());
  if (e == "rgb8") {
    cv::Mat rgb(h, w, CV_8UC3, data, m.step());
    cv::Mat bgr(h, w, CV_8UC3);
    const int from_to[] = {0, 2, 1, 1, 2, 0};
    cv::mixChannels(&rgb, 1, &bgr, 1, from_to, 3);
    return bgr;
  }
  throw InvalidInput("image encoding '" + e + "' is not supported");
}

}  // namespace tactile::dds
