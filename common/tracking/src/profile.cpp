#include "tactile/tracking/profile.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tactile/core/error.hpp"

#ifndef TACTILE_SOURCE_PROFILES
#define TACTILE_SOURCE_PROFILES ""
#endif

namespace tactile::tracking {

namespace {

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw InvalidInput("sensor profile " + origin + ": " + what);
}

std::string where(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

template <class T>
T scalar(const YAML::Node& n, const std::string& key, const std::string& origin) {
  if (!n || !n.IsScalar()) fail(origin, key + " must be a single value" + (n ? where(n) : ""));
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(origin, key + ": '" + n.Scalar() + "' is not a valid value" + where(n));
  }
}

float number(const YAML::Node& n, const std::string& key, const std::string& origin) {
  const double v = scalar<double>(n, key, origin);
  if (!std::isfinite(v)) fail(origin, key + " is not a finite number" + where(n));
  return static_cast<float>(v);
}

cv::Point2f point(const YAML::Node& n, const std::string& key, const std::string& origin) {
  if (!n.IsSequence() || n.size() != 2) fail(origin, key + " must be a pair [x, y]" + where(n));
  return {number(n[0], key, origin), number(n[1], key, origin)};
}

std::vector<cv::Point2f> points(const YAML::Node& n, const std::string& key, const std::string& origin) {
  std::vector<cv::Point2f> out;
  if (!n) return out;
  if (!n.IsSequence()) fail(origin, key + " must be a list of [x, y] pairs" + where(n));
  for (size_t i = 0; i < n.size(); ++i) out.push_back(point(n[i], key + "[" + std::to_string(i) + "]", origin));
  return out;
}

void check_keys(const YAML::Node& n, const std::string& section, std::initializer_list<const char*> known,
                const std::string& origin) {
  if (!n.IsMap()) fail(origin, (section.empty() ? "the document" : section) + " must be a mapping" + where(n));
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    for (const char* q : known) ok = ok || k == q;
    if (!ok) {
      std::string list;
      for (const char* q : known) list += (list.empty() ? "" : ", ") + std::string(q);
      fail(origin, "unknown key '" + (section.empty() ? "" : section + ".") + k + "'" + where(kv.first) +
                       " (known: " + list + ")");
    }
  }
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string pair_text(cv::Point2f p) { return "[" + fmt(p.x) + ", " + fmt(p.y) + "]"; }

std::string list_text(const std::vector<cv::Point2f>& v, const std::string& indent) {
  if (v.empty()) return "[]";
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += (i % 6 == 0) ? ",\n" + indent : ", ";
    s += pair_text(v[i]);
  }
  return s + "]";
}

std::string self_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path().string();
}

}  // namespace

SensorProfile SensorProfile::scaled_to(cv::Size size) const {
  SensorProfile p = *this;
  if (size == model.image_size) return p;
  const float sx = static_cast<float>(size.width) / static_cast<float>(model.image_size.width);
  const float sy = static_cast<float>(size.height) / static_cast<float>(model.image_size.height);
  p.model = model.scaled_to(size);
  if (grid) {
    p.grid->x_min *= sx, p.grid->x_max *= sx, p.grid->y_min *= sy, p.grid->y_max *= sy;
  }
  return p;
}

void SensorProfile::validate() const {
  try {
    model.validate();
  } catch (const InvalidInput& e) {
    fail(origin.empty() ? name : origin, e.what());
  }
  if (!(fps >= 0.0 && fps < 10000.0)) fail(origin, "camera fps " + fmt(fps) + " must be 0..10000");
  if (grid) {
    const auto& g = *grid;
    if (!(std::isfinite(g.x_min) && std::isfinite(g.x_max) && std::isfinite(g.y_min) && std::isfinite(g.y_max)) ||
        g.x_max <= g.x_min || g.y_max <= g.y_min) {
      fail(origin, "grid bounds must be finite with x_max > x_min and y_max > y_min");
    }
  }
}

SensorProfile parse_profile(std::istream& in, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    fail(origin, std::string("not valid YAML: ") + e.what());
  }
  if (!root || root.IsNull()) fail(origin, "is empty");
  check_keys(root, "", {"name", "description", "camera", "markers", "lattice", "gel", "lighting", "grid"}, origin);
  SensorProfile p;
  p.origin = origin;
  if (root["name"]) p.name = scalar<std::string>(root["name"], "name", origin);
  if (root["description"]) p.description = scalar<std::string>(root["description"], "description", origin);
  MarkerModel& m = p.model;
  const YAML::Node cam = root["camera"];
  if (!cam) fail(origin, "camera {width, height} is missing");
  check_keys(cam, "camera", {"width", "height", "fps"}, origin);
  m.image_size = {scalar<int>(cam["width"], "camera.width", origin), scalar<int>(cam["height"], "camera.height", origin)};
  if (cam["fps"]) p.fps = number(cam["fps"], "camera.fps", origin);
  const YAML::Node mk = root["markers"];
  if (!mk) fail(origin, "markers is missing");
  check_keys(mk, "markers", {"polarity", "radius", "radius_range", "radius_field", "contrast", "min_contrast",
                             "blur_sigma"},
             origin);
  if (mk["polarity"]) {
    try {
      m.polarity = parse_polarity(scalar<std::string>(mk["polarity"], "markers.polarity", origin));
    } catch (const InvalidInput& e) {
      fail(origin, std::string(e.what()) + where(mk["polarity"]));
    }
  }
  m.radius = number(mk["radius"], "markers.radius", origin);
  if (mk["radius_range"]) {
    const cv::Point2f r = point(mk["radius_range"], "markers.radius_range", origin);
    m.radius_min = r.x, m.radius_max = r.y;
  } else {
    m.radius_min = 0.7f * m.radius, m.radius_max = 1.3f * m.radius;
  }
  m.radius_field = QuadraticField::constant(m.radius);
  if (const YAML::Node f = mk["radius_field"]) {
    if (!f.IsSequence() || f.size() != 6) fail(origin, "markers.radius_field must be a list of 6 numbers" + where(f));
    for (size_t k = 0; k < 6; ++k) m.radius_field.c[k] = number(f[k], "markers.radius_field", origin);
  }
  m.contrast = mk["contrast"] ? number(mk["contrast"], "markers.contrast", origin) : 40.f;
  m.min_contrast = mk["min_contrast"] ? number(mk["min_contrast"], "markers.min_contrast", origin)
                                      : std::max(5.f, 0.3f * m.contrast);
  if (mk["blur_sigma"]) m.blur_sigma = number(mk["blur_sigma"], "markers.blur_sigma", origin);
  const YAML::Node lat = root["lattice"];
  if (!lat) fail(origin, "lattice {kind, spacing} is missing");
  check_keys(lat, "lattice", {"kind", "spacing", "basis", "sites"}, origin);
  if (lat["kind"]) {
    try {
      m.lattice = parse_lattice(scalar<std::string>(lat["kind"], "lattice.kind", origin));
    } catch (const InvalidInput& e) {
      fail(origin, std::string(e.what()) + where(lat["kind"]));
    }
  }
  m.spacing = number(lat["spacing"], "lattice.spacing", origin);
  if (const YAML::Node b = lat["basis"]) {
    const auto v = points(b, "lattice.basis", origin);
    if (v.size() != 2) fail(origin, "lattice.basis must be two [x, y] steps" + where(b));
    m.basis = {v[0], v[1]};
  }
  m.sites = points(lat["sites"], "lattice.sites", origin);
  if (const YAML::Node g = root["gel"]) {
    check_keys(g, "gel", {"polygon"}, origin);
    m.gel.polygon = points(g["polygon"], "gel.polygon", origin);
  }
  if (const YAML::Node l = root["lighting"]) {
    check_keys(l, "lighting", {"background", "spread"}, origin);
    if (l["background"]) m.background = number(l["background"], "lighting.background", origin);
    if (l["spread"]) m.background_spread = number(l["spread"], "lighting.spread", origin);
  }
  if (const YAML::Node g = root["grid"]) {
    check_keys(g, "grid", {"x_min", "x_max", "y_min", "y_max"}, origin);
    p.grid = GridBounds{number(g["x_min"], "grid.x_min", origin), number(g["x_max"], "grid.x_max", origin),
                        number(g["y_min"], "grid.y_min", origin), number(g["y_max"], "grid.y_max", origin)};
  }
  p.validate();
  return p;
}

SensorProfile parse_profile(const std::string& yaml, const std::string& origin) {
  std::istringstream in(yaml);
  return parse_profile(in, origin);
}

std::string profile_yaml(const SensorProfile& p) {
  const MarkerModel& m = p.model;
  std::ostringstream o;
  o << "# tactile sensor profile (docs/tracking.md); lengths in pixels of the camera size\n";
  // Names and descriptions are quoted (YAML double-quoted scalars: backslash and quote escaped).
  const auto quoted = [](const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      q += c == '\n' ? ' ' : c;
    }
    return q + "\"";
  };
  if (!p.name.empty()) o << "name: " << quoted(p.name) << "\n";
  if (!p.description.empty()) o << "description: " << quoted(p.description) << "\n";
  o << "camera: {width: " << m.image_size.width << ", height: " << m.image_size.height;
  if (p.fps > 0) o << ", fps: " << fmt(p.fps);
  o << "}\n";
  o << "markers:\n  polarity: " << polarity_name(m.polarity) << "\n  radius: " << fmt(m.radius)
    << "\n  radius_range: [" << fmt(m.radius_min) << ", " << fmt(m.radius_max) << "]\n  radius_field: [";
  for (size_t k = 0; k < 6; ++k) o << (k ? ", " : "") << fmt(m.radius_field.c[k]);
  o << "]\n  contrast: " << fmt(m.contrast) << "\n  min_contrast: " << fmt(m.min_contrast)
    << "\n  blur_sigma: " << fmt(m.blur_sigma) << "\n";
  o << "lattice:\n  kind: " << lattice_name(m.lattice) << "\n  spacing: " << fmt(m.spacing) << "\n";
  if (m.lattice != LatticeKind::Irregular) o << "  basis: [" << pair_text(m.basis[0]) << ", " << pair_text(m.basis[1]) << "]\n";
  o << "  sites: " << list_text(m.sites, "          ") << "\n";
  if (!m.gel.polygon.empty()) o << "gel:\n  polygon: " << list_text(m.gel.polygon, "            ") << "\n";
  o << "lighting: {background: " << fmt(m.background) << ", spread: " << fmt(m.background_spread) << "}\n";
  if (p.grid) {
    o << "grid: {x_min: " << fmt(p.grid->x_min) << ", x_max: " << fmt(p.grid->x_max) << ", y_min: " << fmt(p.grid->y_min)
      << ", y_max: " << fmt(p.grid->y_max) << "}\n";
  }
  return o.str();
}

SensorProfile read_profile_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("sensor profile " + path + ": cannot be read");
  return parse_profile(in, path);
}

void write_profile_file(const SensorProfile& p, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw IoError("sensor profile " + path + ": cannot be written");
    out << profile_yaml(p);
    out.flush();
    if (!out) throw IoError("sensor profile " + path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError("sensor profile " + path + ": " + ec.message());
}

std::vector<std::string> profile_search_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("TACTILE_PROFILE_PATH")) {
    std::string s(env);
    size_t a = 0;
    while (a <= s.size()) {
      const size_t b = s.find(':', a);
      const std::string d = s.substr(a, b == std::string::npos ? std::string::npos : b - a);
      if (!d.empty()) dirs.push_back(d);
      if (b == std::string::npos) break;
      a = b + 1;
    }
  }
  const std::string self = self_dir();
  if (!self.empty()) dirs.push_back((std::filesystem::path(self) / ".." / "share" / "tactile" / "profiles").string());
  if (std::string(TACTILE_SOURCE_PROFILES).size()) dirs.emplace_back(TACTILE_SOURCE_PROFILES);
  return dirs;
}

SensorProfile load_profile(const std::string& s) {
  if (s.empty()) throw InvalidInput("sensor profile: no name or path given");
  const bool is_path = s.find('/') != std::string::npos ||
                       (s.size() > 5 && (s.ends_with(".yaml") || s.ends_with(".yml")));
  if (is_path) return read_profile_file(s);
  std::string searched;
  for (const auto& d : profile_search_path()) {
    const auto f = std::filesystem::path(d) / (s + ".yaml");
    if (std::filesystem::is_regular_file(f)) return read_profile_file(f.string());
    searched += (searched.empty() ? "" : ", ") + d;
  }
  throw InvalidInput("sensor profile '" + s + "' not found (looked for " + s + ".yaml in " + searched +
                     "; set TACTILE_PROFILE_PATH or give a path)");
}

}  // namespace tactile::tracking
