#include "tactile/dds/naming.hpp"

#include <cctype>
#include <cstdlib>

#include "tactile/core/error.hpp"

namespace tactile::dds {
namespace {

bool is_token_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

void check_name(std::string_view name, std::string_view what) {
  if (name.empty()) throw InvalidInput(std::string(what) + " is empty");
  if (name.back() == '/') throw InvalidInput(std::string(what) + " '" + std::string(name) + "' ends with '/'");
  bool token_start = true;
  for (char c : name) {
    if (c == '/') {
      if (token_start) throw InvalidInput(std::string(what) + " '" + std::string(name) + "' has an empty token");
      token_start = true;
      continue;
    }
    if (!is_token_char(c) && c != '~' && c != '{' && c != '}') {
      throw InvalidInput(std::string(what) + " '" + std::string(name) + "' contains '" + std::string(1, c) +
                         "' (allowed: letters, digits, '_' and '/')");
    }
    if (token_start && std::isdigit(static_cast<unsigned char>(c))) {
      throw InvalidInput(std::string(what) + " '" + std::string(name) + "' has a token starting with a digit");
    }
    token_start = false;
  }
}

}  // namespace

std::string ros_topic(std::string_view name) {
  if (!name.empty() && name.front() == '/') name.remove_prefix(1);
  check_name(name, "topic name");
  return "rt/" + std::string(name);
}

std::string strip_ros_prefix(std::string_view dds_topic) {
  if (dds_topic.substr(0, 3) == "rt/") dds_topic.remove_prefix(3);
  return std::string(dds_topic);
}

std::string join(std::string_view ns, std::string_view name) {
  while (!ns.empty() && ns.back() == '/') ns.remove_suffix(1);
  while (!name.empty() && name.front() == '/') name.remove_prefix(1);
  if (ns.empty()) return std::string(name);
  if (name.empty()) return std::string(ns);
  return std::string(ns) + "/" + std::string(name);
}

void check_sensor_name(std::string_view sensor) {
  check_name(sensor, "sensor name");
  if (sensor.find('/') != std::string_view::npos) {
    throw InvalidInput("sensor name '" + std::string(sensor) + "' must be a single token (no '/')");
  }
}

std::string sensor_namespace(std::string_view sensor) {
  check_sensor_name(sensor);
  return join("tactile", sensor);
}

std::string sensor_topic(std::string_view sensor, std::string_view leaf) { return join(sensor_namespace(sensor), leaf); }

std::string dds_type_name(std::string_view ros_type) {
  const auto a = ros_type.find('/');
  const auto b = ros_type.rfind('/');
  if (a == std::string_view::npos || a == b) {
    throw InvalidInput("type name '" + std::string(ros_type) + "' is not of the form pkg/msg/Type");
  }
  return std::string(ros_type.substr(0, a)) + "::" + std::string(ros_type.substr(a + 1, b - a - 1)) + "::dds_::" +
         std::string(ros_type.substr(b + 1)) + "_";
}

std::string ros_type_name(std::string_view dds_type) {
  const auto pos = dds_type.find("::dds_::");
  if (pos == std::string_view::npos || dds_type.empty() || dds_type.back() != '_') return std::string(dds_type);
  const auto pkg_end = dds_type.find("::");
  if (pkg_end >= pos) return std::string(dds_type);
  const std::string_view pkg = dds_type.substr(0, pkg_end);
  const std::string_view sub = dds_type.substr(pkg_end + 2, pos - pkg_end - 2);
  std::string_view name = dds_type.substr(pos + 8);
  name.remove_suffix(1);
  return std::string(pkg) + "/" + std::string(sub) + "/" + std::string(name);
}


}  // namespace tactile::dds
