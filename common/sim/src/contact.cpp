#include "tactile/sim/contact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::sim {
namespace {

bool finite(double v) { return std::isfinite(v); }

// Object modulus from hardness: 0 -> 0.05 MPa (foam), 1 -> about 160 MPa (hard plastic, metal behaves
// the same against a 0.5 MPa gel).
double object_modulus_mpa(double hardness) { return 0.05 * std::pow(10.0, 3.5 * hardness); }

double effective_modulus(const ObjectProps& o, const GelParams& g) {
  // Poisson 0.5 for both: (1 - nu^2) = 0.75.
  return 1.0 / (0.75 / g.young_mpa + 0.75 / object_modulus_mpa(o.hardness));
}

// Gel surface contact length of a line contact: the gel window is 32 x 24 mm.
constexpr double kMaxLineHalfLength = 16.0;

double profile(double d, double core, double falloff) {
  if (d <= core) return 1.0;
  const double e = d - core;
  return std::exp(-e * e / (2.0 * falloff * falloff));
}

}  // namespace

const char* shape_name(ObjectShape s) {
  switch (s) {
    case ObjectShape::Sphere: return "sphere";
    case ObjectShape::Cylinder: return "cylinder";
    case ObjectShape::Edge: return "edge";
    case ObjectShape::Flat: return "flat";
    case ObjectShape::Cone: return "cone";
    case ObjectShape::Irregular: return "irregular";
  }
  return "unknown";
}

void ObjectProps::validate() const {
  auto bad = [&](const std::string& what) { throw InvalidInput("object '" + name + "': " + what); };
  if (static_cast<int>(shape) >= kNumObjectShapes) bad("shape id " + std::to_string(static_cast<int>(shape)) + " unknown");
  if (!(finite(size_mm) && size_mm >= 0.1 && size_mm <= 500)) bad("size_mm " + std::to_string(size_mm) + " outside 0.1..500");
  if (!(finite(length_mm) && length_mm >= 0 && length_mm <= 1000))
    bad("length_mm " + std::to_string(length_mm) + " outside 0..1000");
  if (!(finite(hardness) && hardness >= 0 && hardness <= 1)) bad("hardness " + std::to_string(hardness) + " outside 0..1");
  if (!(finite(friction) && friction >= 0.05 && friction <= 3))
    bad("friction " + std::to_string(friction) + " outside 0.05..3");
  if (!finite(orientation_rad)) bad("orientation_rad is not finite");
  if (static_cast<int>(texture) > static_cast<int>(Texture::Print))
    bad("texture id " + std::to_string(static_cast<int>(texture)) + " unknown");
}

void ContactState::validate() const {
  auto bad = [&](const std::string& what) {
    throw InvalidInput("ContactState (sensor '" + sensor + "', object '" + object_name + "'): " + what);
  };
  const float vals[] = {center_x_mm, center_y_mm, radius_mm, normal_force_n, shear_x_n, shear_y_n, torque_nm,
                        slip_velocity_x_mmps, slip_velocity_y_mmps, slip_angular_velocity_radps,
                        object_hardness, friction};
  const char* names[] = {"center_x_mm", "center_y_mm", "radius_mm", "normal_force_n", "shear_x_n", "shear_y_n",
                         "torque_nm", "slip_velocity_x_mmps", "slip_velocity_y_mmps",
                         "slip_angular_velocity_radps", "object_hardness", "friction"};
  for (size_t i = 0; i < std::size(vals); ++i) {
    if (!std::isfinite(vals[i])) bad(std::string(names[i]) + " is not finite");
  }
  if (normal_force_n < 0) bad("normal_force_n " + std::to_string(normal_force_n) + " is negative");
  if (normal_force_n > 200) bad("normal_force_n " + std::to_string(normal_force_n) + " N exceeds 200 N");
  if (radius_mm < 0 || radius_mm > 100) bad("radius_mm " + std::to_string(radius_mm) + " outside 0..100");
  if (std::abs(center_x_mm) > 1000 || std::abs(center_y_mm) > 1000) bad("contact centre more than 1 m off the gel");
  if (slip_state > static_cast<uint8_t>(SlipState::Rolling)) bad("slip_state " + std::to_string(slip_state) + " unknown");
  if (object_shape >= kNumObjectShapes) bad("object_shape " + std::to_string(object_shape) + " unknown");
  if (event_class != 255 && event_class >= 7) bad("event_class " + std::to_string(event_class) + " unknown");
}

void GelParams::validate() const {
  auto check = [](double v, double lo, double hi, const char* name) {
    if (!(std::isfinite(v) && v >= lo && v <= hi)) {
      throw InvalidInput(std::string("gel parameter ") + name + " = " + std::to_string(v) + " outside " +
                         std::to_string(lo) + ".." + std::to_string(hi));
    }
  };
  check(young_mpa, 0.01, 100, "young_mpa");
  check(shear_mpa, 0.005, 50, "shear_mpa");
  check(torsion_mpa, 0.005, 50, "torsion_mpa");
  check(dilation_mm_at_10n, 0, 10, "dilation_mm_at_10n");
  check(dilation_falloff_mm, 0.1, 50, "dilation_falloff_mm");
  check(shear_falloff_mm, 0.1, 50, "shear_falloff_mm");
  check(twist_falloff_mm, 0.1, 50, "twist_falloff_mm");
  check(max_displacement_mm, 0.1, 20, "max_displacement_mm");
  check(relaxation_s, 0, 2, "relaxation_s");
}

double contact_radius_mm(const ObjectProps& o, double p, const GelParams& g) {
  if (!(p > 0)) return 0.0;
  const double es = effective_modulus(o, g);
  double a = 0.0;
  switch (o.shape) {
    case ObjectShape::Sphere: a = std::cbrt(3.0 * p * o.size_mm / (4.0 * es)); break;
    case ObjectShape::Cylinder:
    case ObjectShape::Edge: {
      const double len = std::max(1.0, std::min(o.length_mm, 2.0 * kMaxLineHalfLength));
      a = std::sqrt(4.0 * p * o.size_mm / (std::numbers::pi * len * es));
      break;
    }
    case ObjectShape::Flat: a = o.size_mm * (0.7 + 0.3 * std::min(1.0, p / 8.0)); break;
    case ObjectShape::Cone: a = std::min(o.size_mm, 2.0) + 0.3 * std::sqrt(p / es); break;
    case ObjectShape::Irregular: a = 0.6 * std::cbrt(3.0 * p * o.size_mm / (4.0 * es)); break;
  }
  return std::clamp(a, 0.2, 12.0);
}

double max_torque_nm(const ObjectProps& o, double p, const GelParams& g) {
  return 3.0 * std::numbers::pi * o.friction * p * contact_radius_mm(o, p, g) / 16.0 * 1e-3;
}

ContactField::ContactField(const ContactState& s, const ObjectProps& o, const GelParams& g) {
  s.validate();
  o.validate();
  g.validate();
  max_mm_ = g.max_displacement_mm;
  const double p = s.normal_force_n;
  if (!s.in_contact || p <= 0.0) return;
  active_ = true;
  centre_ = {s.center_x_mm, s.center_y_mm};
  a_ = s.radius_mm > 0 ? static_cast<double>(s.radius_mm) : sim::contact_radius_mm(o, p, g);
  const double h = o.hardness;
  const double mu = o.friction;

  // Patches: one for the regular shapes, a line core for cylinders and edges, a few asperities for an
  // irregular object (fixed by its seed).
  double core_frac = 0.45;
  double shape_gain = 1.0;
  const cv::Point2d dir{std::cos(o.orientation_rad), std::sin(o.orientation_rad)};
  switch (o.shape) {
    case ObjectShape::Sphere: patches_.push_back({centre_, dir, 0.0, 1.0}); break;
    case ObjectShape::Cone:
      patches_.push_back({centre_, dir, 0.0, 1.0});
      core_frac = 0.2;
      shape_gain = 1.2;
      break;
    case ObjectShape::Flat:
      patches_.push_back({centre_, dir, 0.0, 1.0});
      core_frac = 0.85;
      shape_gain = 0.75;
      break;
    case ObjectShape::Cylinder:
    case ObjectShape::Edge:
      patches_.push_back({centre_, dir, std::min(o.length_mm * 0.5, kMaxLineHalfLength), 1.0});
      shape_gain = o.shape == ObjectShape::Edge ? 0.9 : 1.0;
      break;
    case ObjectShape::Irregular: {
      std::mt19937_64 rng(o.seed * 7919 + 3);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      std::uniform_real_distribution<double> w(0.4, 1.0);
      const int n = 3;
      double total = 0;
      for (int i = 0; i < n; ++i) {
        const double spread = 0.35 * std::min(o.size_mm, 8.0);
        const double ox = spread * u(rng), oy = spread * u(rng);
        // The asperities turn with the object.
        const cv::Point2d off{ox * dir.x - oy * dir.y, ox * dir.y + oy * dir.x};
        const double wi = w(rng);
        total += wi;
        patches_.push_back({centre_ + off, dir, 0.0, wi});
      }
      for (auto& pa : patches_) pa.weight /= total;
      break;
    }
  }
  core_ = core_frac * a_;
  amp_n_ = g.dilation_mm_at_10n * std::pow(p / 10.0, 2.0 / 3.0) * (0.35 + 0.65 * h) * shape_gain;
  s_n_ = 0.5 * a_ + g.dilation_falloff_mm;

  // Tangential (Cattaneo-Mindlin).
  const cv::Point2d q{s.shear_x_n, s.shear_y_n};
  double qn = std::hypot(q.x, q.y);
  cv::Point2d qdir = qn > 1e-9 ? q / qn : cv::Point2d{0, 0};
  if (s.slip() == SlipState::GrossSlip) {
    const cv::Point2d v{s.slip_velocity_x_mmps, s.slip_velocity_y_mmps};
    const double vn = std::hypot(v.x, v.y);
    // Translational gross slip (the object moves): the load sits at the friction limit. A rotational gross
    // slip (no translation) leaves the tangential load as given.
    if (vn > 1e-9) {
      if (qn <= 1e-9) qdir = v / vn;
      qn = mu * p;
    }
  }
  const double ratio = std::clamp(qn / std::max(mu * p, 1e-9), 0.0, 1.0);
  const double delta = 3.0 * mu * p / (16.0 * g.shear_mpa * a_) * (1.0 - std::pow(1.0 - ratio, 2.0 / 3.0)) *
                       (0.4 + 0.6 * h);
  delta_ = qdir * delta;
  c_ = a_ * std::cbrt(1.0 - ratio);
  s_s_ = 0.5 * a_ + g.shear_falloff_mm;

  // Torsion.
  const double tmax = 3.0 * std::numbers::pi * mu * p * a_ / 16.0;  // N mm
  double t = s.torque_nm * 1e3;
  if (s.slip() == SlipState::GrossSlip && std::abs(s.slip_angular_velocity_radps) > 1e-6) {
    t = std::copysign(tmax, std::abs(t) > 1e-9 ? t : static_cast<double>(s.slip_angular_velocity_radps));
  }
  const double tr = std::clamp(std::abs(t) / std::max(tmax, 1e-9), 0.0, 1.0);
  theta_ = std::copysign(std::min(3.0 * tr * tmax / (16.0 * g.torsion_mpa * a_ * a_ * a_), 0.35), t) * (0.4 + 0.6 * h);
  if (std::abs(t) < 1e-12) theta_ = 0;
  c_t_ = 0.6 * a_ * std::cbrt(1.0 - tr);
  s_t_ = 0.4 * a_ + g.twist_falloff_mm;
}

cv::Point2d ContactField::displacement_mm(cv::Point2d p) const {
  if (!active_) return {0, 0};
  cv::Point2d u{0, 0};
  // Dilation about each patch core (a point or a segment).
  for (const auto& pa : patches_) {
    const cv::Point2d rel = p - pa.c;
    const double along = std::clamp(rel.dot(pa.dir), -pa.half_length, pa.half_length);
    const cv::Point2d n = rel - pa.dir * along;
    const double d = std::hypot(n.x, n.y);
    if (d < 1e-9) continue;
    const double ramp = d < core_ ? d / std::max(core_, 1e-6) : profile(d, core_, s_n_);
    u += n * (pa.weight * amp_n_ * ramp / d);
  }
  const cv::Point2d rel = p - centre_;
  const double d = std::hypot(rel.x, rel.y);
  // Shear: uniform on the stick core, decaying outside (the rim slips first).
  u += delta_ * profile(d, c_, s_s_);
  // Twist: rotation angle decaying away from the core.
  if (theta_ != 0.0) {
    const double ang = theta_ * profile(d, c_t_, s_t_);
    const double ca = std::cos(ang), sa = std::sin(ang);
    u += cv::Point2d{ca * rel.x - sa * rel.y - rel.x, sa * rel.x + ca * rel.y - rel.y};
  }
  // The gel cannot stretch without bound: soft saturation at max_displacement_mm.
  const double m = std::hypot(u.x, u.y);
  if (m > 1e-12) u *= max_mm_ * std::tanh(m / max_mm_) / m;
  return u;
}

}  // namespace tactile::sim
