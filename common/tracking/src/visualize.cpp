#include "tactile/tracking/visualize.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
void check_field(const Field& f, const char* who) {
  if (f.rows <= 0 || f.cols <= 0 || f.dx.size() != f.size() || f.dy.size() != f.size()) {
    throw InvalidInput(std::string(who) + ": field of " + std::to_string(f.rows) + "x" + std::to_string(f.cols) +
                       " cells holds " + std::to_string(f.dx.size()) + " dx and " + std::to_string(f.dy.size()) +
                       " dy values");
  }
}

void to_bgr(cv::Mat& image) {
  if (image.empty()) throw InvalidInput("draw: empty image");
  if (image.type() == CV_8UC1) {
    cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  } else if (image.type() == CV_8UC4) {
    cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  } else if (image.type() != CV_8UC3) {
    throw InvalidInput("draw: image type " + std::to_string(image.type()) + " is not 8-bit grey/BGR/BGRA");
  }
}
}  // namespace

void hsv_of(float dx, float dy, float max_magnitude, float& hue_deg, float& value) {
  if (!std::isfinite(dx) || !std::isfinite(dy)) {
    hue_deg = 0.f;
    value = 0.f;
    return;
  }
  const float mag = std::hypot(dx, dy);
  float ang = std::atan2(dy, dx) * 180.f / std::numbers::pi_v<float>;
  if (ang < 0) ang += 360.f;
  if (ang >= 360.f) ang -= 360.f;
  hue_deg = ang;
  value = max_magnitude > 0 ? std::clamp(mag / max_magnitude, 0.f, 1.f) : 0.f;
}

cv::Mat field_to_hsv(const Field& field, const HsvOptions& options) {
  check_field(field, "field_to_hsv");
  float max_mag = options.max_magnitude;
  if (max_mag <= 0) {
    max_mag = 0;
    for (size_t i = 0; i < field.size(); ++i) {
      const float m = std::hypot(field.dx[i], field.dy[i]);
      if (std::isfinite(m)) max_mag = std::max(max_mag, m);
    }
  }
  cv::Mat hsv(field.rows, field.cols, CV_8UC3);
  for (int r = 0; r < field.rows; ++r) {
    auto* row = hsv.ptr<cv::Vec3b>(r);
    for (int c = 0; c < field.cols; ++c) {
      float h = 0, v = 0;
      hsv_of(field.x(r, c), field.y(r, c), max_mag, h, v);
      row[c] = cv::Vec3b(static_cast<uint8_t>(std::lround(h / 2.f) % 180), 255,
                         static_cast<uint8_t>(std::lround(v * 255.f)));
    }
  }
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  cv::Size size = options.size == cv::Size() ? cv::Size(field.cols * 10, field.rows * 10) : options.size;
  if (size.width <= 0 || size.height <= 0) {
    throw InvalidInput("field_to_hsv: output size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                       " is not positive");
  }
  cv::Mat out;
  cv::resize(bgr, out, size, 0, 0, options.nearest ? cv::INTER_NEAREST : cv::INTER_LINEAR);
  return out;
}

void draw_field_arrows(cv::Mat& image, const Field& field, const ArrowOptions& options) {
  check_field(field, "draw_field_arrows");
  to_bgr(image);
  const int step = std::max(1, options.step);
  const auto& b = field.bounds;
  for (int r = 0; r < field.rows; r += step) {
    for (int c = 0; c < field.cols; c += step) {
      const float fx = field.cols > 1 ? static_cast<float>(c) / static_cast<float>(field.cols - 1) : 0.f;
      const float fy = field.rows > 1 ? static_cast<float>(r) / static_cast<float>(field.rows - 1) : 0.f;
      const cv::Point2f p(b.x_min + fx * (b.x_max - b.x_min), b.y_min + fy * (b.y_max - b.y_min));
      const cv::Point2f d(field.x(r, c), field.y(r, c));
      if (!std::isfinite(d.x) || !std::isfinite(d.y)) continue;
      const cv::Point2f q = p + options.scale * d;
      constexpr int kShift = 4;  // sub-pixel drawing
      auto fixed = [](cv::Point2f v) { return cv::Point(cvRound(v.x * 16), cvRound(v.y * 16)); };
      if (cv::norm(q - p) < 0.5) {
        cv::circle(image, fixed(p), 1 << kShift, options.color, -1, cv::LINE_AA, kShift);
      } else {
        cv::arrowedLine(image, fixed(p), fixed(q), options.color, options.thickness, cv::LINE_AA, kShift, 0.3);
      }
    }
  }
}

void draw_markers(cv::Mat& image, std::span<const cv::Point2f> current, std::span<const uint8_t> tracked,
                  std::span<const cv::Point2f> reference, int radius) {
  to_bgr(image);
  auto fixed = [](cv::Point2f v) { return cv::Point(cvRound(v.x * 16), cvRound(v.y * 16)); };
  for (size_t i = 0; i < current.size(); ++i) {
    const auto& p = current[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const bool ok = tracked.empty() || (i < tracked.size() && tracked[i]);
    const cv::Scalar color = ok ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255);
    if (i < reference.size() && std::isfinite(reference[i].x) && std::isfinite(reference[i].y)) {
      cv::line(image, fixed(reference[i]), fixed(p), cv::Scalar(255, 200, 0), 1, cv::LINE_AA, 4);
    }
    cv::circle(image, fixed(p), radius * 16, color, 1, cv::LINE_AA, 4);
  }
}

}  // namespace tactile::tracking
