#include "tactile/dds/validate.hpp"

#include <cmath>

#include "tactile/core/events.hpp"

namespace tactile::dds {
namespace {

constexpr uint32_t kMaxImageSide = 16384;
constexpr uint32_t kMaxGridSide = 1024;
constexpr float kMaxDisplacementPx = 10000.f;

std::string n(size_t v) { return std::to_string(v); }

template <class Seq>
Invalid all_finite(const Seq& v, const char* field, float limit) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return std::string(field) + "[" + n(i) + "] is not finite";
    if (std::fabs(v[i]) > limit) return std::string(field) + "[" + n(i) + "] = " + std::to_string(v[i]) + " is out of range";
  }
  return std::nullopt;
}

Invalid finite(float v, const char* field) {
  if (!std::isfinite(v)) return std::string(field) + " is not finite";
  return std::nullopt;
}

Invalid probabilities_ok(const float* p, size_t count, const std::string& field) {
  double sum = 0;
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(p[i]) || p[i] < -1e-6f || p[i] > 1.f + 1e-6f) {
      return field + "[" + n(i) + "] = " + std::to_string(p[i]) + " is not a probability";
    }
    sum += p[i];
  }
  if (std::fabs(sum - 1.0) > 1e-3) return field + " sum to " + std::to_string(sum) + ", not 1";
  return std::nullopt;
}

}  // namespace

int bytes_per_pixel(const std::string& e) {
  if (e == "mono8" || e == "8UC1") return 1;
  if (e == "bgr8" || e == "rgb8" || e == "8UC3") return 3;
  if (e == "bgra8" || e == "rgba8" || e == "8UC4") return 4;
  if (e == "mono16" || e == "16UC1") return 2;
  return 0;
}

Invalid validate(const builtin_interfaces::msg::Time& m) {
  if (m.nanosec() >= 1'000'000'000u) return "stamp.nanosec = " + n(m.nanosec()) + " is not below 1e9";
  return std::nullopt;
}

Invalid validate(const std_msgs::msg::Header& m) { return validate(m.stamp()); }

Invalid validate(const sensor_msgs::msg::Image& m) {
  if (auto e = validate(m.header())) return e;
  if (m.width() == 0u || m.height() == 0u) return "image is empty (" + n(m.width()) + "x" + n(m.height()) + ")";
  if (m.width() > kMaxImageSide || m.height() > kMaxImageSide) {
    return "image size " + n(m.width()) + "x" + n(m.height()) + " is implausible";
  }
  const int bpp = bytes_per_pixel(m.encoding());
  if (bpp == 0) return "encoding '" + m.encoding() + "' is not supported (mono8, bgr8, rgb8, bgra8, rgba8, mono16)";
  if (m.is_bigendian() > 1) return "is_bigendian = " + n(m.is_bigendian()) + " is not 0 or 1";
  const uint64_t min_step = static_cast<uint64_t>(m.width()) * static_cast<uint64_t>(bpp);
  if (m.step() < min_step) return "step " + n(m.step()) + " is less than width*bytes_per_pixel " + n(min_step);
  const uint64_t expected = static_cast<uint64_t>(m.step()) * m.height();
  if (m.data().size() != expected) {
    return "data has " + n(m.data().size()) + " bytes, step*height is " + n(expected);
  }
  return std::nullopt;
}

Invalid validate(const sensor_msgs::msg::CompressedImage& m) {
  if (auto e = validate(m.header())) return e;
  if (m.format().empty()) return std::string("format is empty");
  if (m.data().empty()) return std::string("data is empty");
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::Counter& m) {
  if (m.name().empty()) return std::string("counter name is empty");
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::DisplacementField& m) {
  if (auto e = validate(m.header())) return e;
  if (m.rows() == 0u || m.cols() == 0u || m.rows() > kMaxGridSide || m.cols() > kMaxGridSide) {
    return "grid " + n(m.rows()) + "x" + n(m.cols()) + " is not a valid size";
  }
  const size_t cells = static_cast<size_t>(m.rows()) * m.cols();
  if (m.dx().size() != cells) return "dx has " + n(m.dx().size()) + " values, rows*cols is " + n(cells);
  if (m.dy().size() != cells) return "dy has " + n(m.dy().size()) + " values, rows*cols is " + n(cells);
  if (auto e = all_finite(m.dx(), "dx", kMaxDisplacementPx)) return e;
  if (auto e = all_finite(m.dy(), "dy", kMaxDisplacementPx)) return e;
  for (float v : {m.grid_x_min(), m.grid_x_max(), m.grid_y_min(), m.grid_y_max()}) {
    if (!std::isfinite(v)) return std::string("grid bounds are not finite");
  }
  if (m.markers_tracked() > m.markers_expected() && m.markers_expected() > 0) {
    return "markers_tracked " + n(m.markers_tracked()) + " exceeds markers_expected " + n(m.markers_expected());
  }
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::ContactEvent& m) {
  if (auto e = validate(m.header())) return e;
  if (!is_event_id(m.class_id())) return "class_id " + n(m.class_id()) + " is not a contact event (0..6)";
  if (auto e = probabilities_ok(m.probabilities().data(), m.probabilities().size(), "probabilities")) return e;
  if (auto e = validate(m.window_start())) return e;
  if (auto e = validate(m.window_end())) return e;
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::PredictedFields& m) {
  if (auto e = validate(m.header())) return e;
  if (m.rows() == 0u || m.cols() == 0u || m.rows() > kMaxGridSide || m.cols() > kMaxGridSide) {
    return "grid " + n(m.rows()) + "x" + n(m.cols()) + " is not a valid size";
  }
  if (m.horizons() == 0u || m.horizons() > 1000u) return "horizons = " + n(m.horizons()) + " is not valid";
  if (m.stamps().size() != m.horizons()) return "stamps has " + n(m.stamps().size()) + " entries, horizons is " + n(m.horizons());
  const size_t cells = static_cast<size_t>(m.rows()) * m.cols() * m.horizons();
  if (m.dx().size() != cells) return "dx has " + n(m.dx().size()) + " values, horizons*rows*cols is " + n(cells);
  if (m.dy().size() != cells) return "dy has " + n(m.dy().size()) + " values, horizons*rows*cols is " + n(cells);
  if (auto e = all_finite(m.dx(), "dx", kMaxDisplacementPx)) return e;
  if (auto e = all_finite(m.dy(), "dy", kMaxDisplacementPx)) return e;
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::ContactForecast& m) {
  if (auto e = validate(m.header())) return e;
  if (m.horizons() == 0u || m.horizons() > 1000u) return "horizons = " + n(m.horizons()) + " is not valid";
  if (m.stamps().size() != m.horizons()) return "stamps has " + n(m.stamps().size()) + " entries, horizons is " + n(m.horizons());
  if (m.class_ids().size() != m.horizons()) return "class_ids has " + n(m.class_ids().size()) + " entries, horizons is " + n(m.horizons());
  if (m.probabilities().size() != static_cast<size_t>(kNumEventClasses) * m.horizons()) {
    return "probabilities has " + n(m.probabilities().size()) + " values, 7*horizons is " + n(7u * m.horizons());
  }
  for (size_t h = 0; h < m.horizons(); ++h) {
    if (!is_event_id(m.class_ids()[h])) return "class_ids[" + n(h) + "] = " + n(m.class_ids()[h]) + " is not 0..6";
    if (auto e = probabilities_ok(m.probabilities().data() + 7 * h, 7, "probabilities of horizon " + n(h + 1))) return e;
  }
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::GripperCommand& m) {
  if (auto e = validate(m.header())) return e;
  if (m.mode() > 2) return "mode " + n(m.mode()) + " is not POSITION(0), STOP(1) or OPEN(2)";
  if (auto e = finite(m.opening_m(), "opening_m")) return e;
  if (m.opening_m() < 0.f || m.opening_m() > 1.f) return "opening_m = " + std::to_string(m.opening_m()) + " is outside 0..1 m";
  if (!std::isfinite(m.speed_mps()) || m.speed_mps() <= 0.f) return "speed_mps = " + std::to_string(m.speed_mps()) + " must be > 0";
  if (!std::isfinite(m.force_n()) || m.force_n() <= 0.f) return "force_n = " + std::to_string(m.force_n()) + " must be > 0";
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::GripperState& m) {
  if (auto e = validate(m.header())) return e;
  if (m.status() > 4) return "status " + n(m.status()) + " is not 0..4";
  if (auto e = finite(m.opening_m(), "opening_m")) return e;
  if (auto e = finite(m.velocity_mps(), "velocity_mps")) return e;
  if (auto e = finite(m.force_n(), "force_n")) return e;
  if (auto e = finite(m.target_opening_m(), "target_opening_m")) return e;
  return std::nullopt;  // object_lift_m is NaN on real hardware by definition
}

Invalid validate(const tactile_msgs::msg::ContactState& m) {
  if (auto e = validate(m.header())) return e;
  for (auto [v, name] : {std::pair{m.center_x_mm(), "center_x_mm"}, {m.center_y_mm(), "center_y_mm"},
                         {m.radius_mm(), "radius_mm"}, {m.normal_force_n(), "normal_force_n"},
                         {m.shear_x_n(), "shear_x_n"}, {m.shear_y_n(), "shear_y_n"}, {m.torque_nm(), "torque_nm"}}) {
    if (auto e = finite(v, name)) return e;
  }
  if (m.slip_state() > 4) return "slip_state " + n(m.slip_state()) + " is not 0..4";
  if (m.event_class() != 255 && !is_event_id(m.event_class())) return "event_class " + n(m.event_class()) + " is not 0..6 or 255";
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::Diagnostics& m) {
  if (auto e = validate(m.header())) return e;
  if (m.level() > 3) return "level " + n(m.level()) + " is not OK(0), WARN(1), ERROR(2) or STALE(3)";
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::Command& m) {
  if (auto e = validate(m.header())) return e;
  if (m.verb().empty()) return std::string("verb is empty");
  return std::nullopt;
}

Invalid validate(const tactile_msgs::msg::OrchestratorState& m) {
  if (auto e = validate(m.header())) return e;
  if (m.phase() > 8) return "phase " + n(m.phase()) + " is not 0..8";
  if (m.mode() > 1) return "mode " + n(m.mode()) + " is not CLOSED_LOOP(0) or OPEN_LOOP(1)";
  if (m.reaction() > 2) return "reaction " + n(m.reaction()) + " is not NONE(0), DETECTED(1) or PREDICTED(2)";
  if (auto e = finite(m.target_opening_m(), "target_opening_m")) return e;
  if (auto e = finite(m.force_limit_n(), "force_limit_n")) return e;
  if (auto e = finite(m.contact_opening_m(), "contact_opening_m")) return e;
  return std::nullopt;
}

}  // namespace tactile::dds
