#include "tactile/tracking/marker_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

namespace {
bool finite_positive(float v) { return std::isfinite(v) && v > 0.f; }
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

std::string_view polarity_name(Polarity p) { return p == Polarity::Bright ? "bright" : "dark"; }

Polarity parse_polarity(std::string_view t) {
  if (t == "dark") return Polarity::Dark;
  if (t == "bright") return Polarity::Bright;
  throw InvalidInput("marker polarity '" + std::string(t) + "' is not dark or bright");
}

std::string_view lattice_name(LatticeKind k) {
  switch (k) {
    case LatticeKind::Square: return "square";
    case LatticeKind::Hexagonal: return "hexagonal";
    case LatticeKind::Irregular: return "irregular";
  }
  return "irregular";
}

LatticeKind parse_lattice(std::string_view t) {
  if (t == "square") return LatticeKind::Square;
  if (t == "hexagonal") return LatticeKind::Hexagonal;
  if (t == "irregular") return LatticeKind::Irregular;
  throw InvalidInput("lattice '" + std::string(t) + "' is not square, hexagonal or irregular");
}

float QuadraticField::at(cv::Point2f p, cv::Size image) const {
  const float u = p.x / static_cast<float>(std::max(1, image.width));
  const float v = p.y / static_cast<float>(std::max(1, image.height));
  return c[0] + c[1] * u + c[2] * v + c[3] * u * u + c[4] * u * v + c[5] * v * v;
}

QuadraticField QuadraticField::constant(float value) {
  QuadraticField f;
  f.c[0] = value;
  return f;
}

QuadraticField QuadraticField::fit(const std::vector<cv::Point2f>& pts, const std::vector<float>& vals, cv::Size image) {
  std::vector<float> sorted(vals);
  if (sorted.empty()) return constant(0.f);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const float median = sorted[sorted.size() / 2];
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  if (pts.size() < 12 || x1 - x0 < 0.4f * static_cast<float>(image.width) ||
      y1 - y0 < 0.4f * static_cast<float>(image.height)) {
    return constant(median);
  }
  std::vector<uint8_t> use(pts.size(), 1);
  QuadraticField f = constant(median);
  for (int round = 0; round < 2; ++round) {
    Eigen::MatrixXd A(static_cast<Eigen::Index>(pts.size()), 6);
    Eigen::VectorXd b(static_cast<Eigen::Index>(pts.size()));
    Eigen::Index n = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      const double u = pts[i].x / image.width, v = pts[i].y / image.height;
      A.row(n) << 1, u, v, u * u, u * v, v * v;
      b(n++) = vals[i];
    }
    if (n < 12) break;
    const Eigen::VectorXd c = A.topRows(n).colPivHouseholderQr().solve(b.head(n));
    if (!c.allFinite()) break;
    for (int k = 0; k < 6; ++k) f.c[static_cast<size_t>(k)] = static_cast<float>(c(k));
    std::vector<float> res;
    for (size_t i = 0; i < pts.size(); ++i) res.push_back(std::abs(vals[i] - f.at(pts[i], image)));
    std::vector<float> r2(res);
    std::nth_element(r2.begin(), r2.begin() + static_cast<std::ptrdiff_t>(r2.size() / 2), r2.end());
    const float limit = std::max(1e-3f, 3.f * r2[r2.size() / 2]);
    for (size_t i = 0; i < pts.size(); ++i) use[i] = res[i] <= limit;
  }
  return f;
}

bool GelRegion::contains(cv::Point2f p, float margin) const {
  if (polygon.size() < 3) return true;
  const double d = cv::pointPolygonTest(polygon, p, margin > 0.f);
  return margin > 0.f ? d >= -static_cast<double>(margin) : d >= 0.0;
}

double GelRegion::area() const { return polygon.size() < 3 ? 0.0 : cv::contourArea(polygon); }

float MarkerModel::radius_at(cv::Point2f p) const {
  const float r = radius_field.at(p, image_size);
  if (!std::isfinite(r)) return radius;
  return std::clamp(r, radius_min, radius_max);
}

float MarkerModel::spacing_at(cv::Point2f p) const {
  return radius > 0.f ? spacing * radius_at(p) / radius : spacing;
}

MarkerModel MarkerModel::scaled_to(cv::Size size) const {
  if (size == image_size) return *this;
  if (image_size.width <= 0 || image_size.height <= 0 || size.width <= 0 || size.height <= 0) {
    throw InvalidInput("marker model: cannot scale from " + std::to_string(image_size.width) + "x" +
                       std::to_string(image_size.height) + " to " + std::to_string(size.width) + "x" +
                       std::to_string(size.height));
  }
  const double sx = static_cast<double>(size.width) / image_size.width;
  const double sy = static_cast<double>(size.height) / image_size.height;
  if (std::abs(sx / sy - 1.0) > 0.02) {
    throw InvalidInput("marker model measured at " + std::to_string(image_size.width) + "x" +
                       std::to_string(image_size.height) + " does not fit images of " + std::to_string(size.width) +
                       "x" + std::to_string(size.height) + " (another aspect ratio: calibrate this sensor again)");
  }
  const auto s = static_cast<float>(sx);
  MarkerModel m = *this;
  m.image_size = size;
  m.radius *= s, m.radius_min *= s, m.radius_max *= s, m.spacing *= s, m.blur_sigma *= s;
  for (auto& c : m.radius_field.c) c *= s;  // the field is over normalised coordinates: only its values scale
  for (auto& b : m.basis) b *= s;
  for (auto& p : m.sites) p = {p.x * s, p.y * static_cast<float>(sy)};
  for (auto& p : m.gel.polygon) p = {p.x * s, p.y * static_cast<float>(sy)};
  return m;
}

MarkerModel MarkerModel::mirrored() const {
  MarkerModel m = *this;
  const auto w1 = static_cast<float>(image_size.width - 1);
  // f(u) -> f(1 - u): c0 + c1 (1-u) + c2 v + c3 (1-u)^2 + c4 (1-u) v + c5 v^2.
  const auto c = radius_field.c;
  m.radius_field.c = {c[0] + c[1] + c[3], -c[1] - 2 * c[3], c[2] + c[4], c[3], -c[4], c[5]};
  for (auto& p : m.sites) p.x = w1 - p.x;
  for (auto& p : m.gel.polygon) p.x = w1 - p.x;
  std::reverse(m.gel.polygon.begin(), m.gel.polygon.end());
  for (auto& b : m.basis) b.x = -b.x;
  if (m.basis[0].x < 0) m.basis[0] = -m.basis[0];
  return m;
}

void MarkerModel::validate() const {
  const auto bad = [](const std::string& what) { throw InvalidInput("marker model: " + what); };
  if (image_size.width < 16 || image_size.height < 16 || image_size.width > 16384 || image_size.height > 16384) {
    bad("image size " + std::to_string(image_size.width) + "x" + std::to_string(image_size.height) +
        " must be 16..16384 per side");
  }
  if (!finite_positive(radius)) bad("radius " + num(radius) + " must be a positive number");
  if (!finite_positive(radius_min) || !finite_positive(radius_max) || radius_min > radius || radius_max < radius) {
    bad("radius range " + num(radius_min) + ".." + num(radius_max) + " must contain the radius " + num(radius));
  }
  for (float c : radius_field.c) {
    if (!std::isfinite(c)) bad("radius field has a non-finite coefficient");
  }
  if (!finite_positive(spacing) || spacing < 2.f * radius) {
    bad("spacing " + num(spacing) + " must be a number of at least twice the radius " + num(radius));
  }
  if (!std::isfinite(contrast) || !std::isfinite(min_contrast) || min_contrast <= 0.f || contrast < min_contrast) {
    bad("contrast " + num(contrast) + " and min_contrast " + num(min_contrast) +
        " must be finite with 0 < min_contrast <= contrast");
  }
  if (!std::isfinite(blur_sigma) || blur_sigma < 0.f) bad("blur_sigma " + num(blur_sigma) + " must be >= 0");
  if (!std::isfinite(background) || !std::isfinite(background_spread)) bad("lighting values must be finite");
  if (!gel.polygon.empty() && gel.polygon.size() < 3) bad("gel polygon needs at least 3 points");
  const auto on_image = [&](cv::Point2f p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && p.x >= -0.5f && p.y >= -0.5f &&
           p.x <= static_cast<float>(image_size.width) - 0.5f && p.y <= static_cast<float>(image_size.height) - 0.5f;
  };
  for (const auto& p : gel.polygon) {
    if (!on_image(p)) bad("gel polygon point (" + num(p.x) + ", " + num(p.y) + ") is off the image");
  }
  for (const auto& p : sites) {
    if (!on_image(p)) bad("site (" + num(p.x) + ", " + num(p.y) + ") is off the image");
  }
  for (const auto& b : basis) {
    if (!std::isfinite(b.x) || !std::isfinite(b.y)) bad("lattice basis is not finite");
  }
}

std::string describe(const MarkerModel& m) {
  char b[320];
  const double img = static_cast<double>(m.image_size.area());
  std::snprintf(b, sizeof b,
                "%s markers, radius %.1f px (%.1f..%.1f), %s lattice, spacing %.1f px, %zu sites, gel %.0f %% of the "
                "%dx%d image, contrast %.0f (min %.0f)",
                std::string(polarity_name(m.polarity)).c_str(), m.radius, m.radius_min, m.radius_max,
                std::string(lattice_name(m.lattice)).c_str(), m.spacing, m.sites.size(),
                img > 0 ? 100.0 * (m.gel.polygon.empty() ? img : m.gel.area()) / img : 0.0, m.image_size.width,
                m.image_size.height, m.contrast, m.min_contrast);
  return b;
}

}  // namespace tactile::tracking
