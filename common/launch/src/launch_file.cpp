#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>

#include "tactile/core/error.hpp"
#include "tactile/launch/launch.hpp"

namespace tactile::launch {
namespace {

std::string substitute(const std::string& s, const std::map<std::string, std::string>& args, const std::string& where) {
  static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)\})");
  std::string out;
  auto begin = std::sregex_iterator(s.begin(), s.end(), var);
  size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    out += s.substr(last, static_cast<size_t>(it->position()) - last);
    const std::string key = (*it)[1];
    auto a = args.find(key);
    if (a == args.end()) throw InvalidInput(where + ": unknown launch argument '${" + key + "}'");
    out += a->second;
    last = static_cast<size_t>(it->position() + it->length());
  }
  return out + s.substr(last);
}

std::map<std::string, std::string> string_map(const YAML::Node& n, const std::string& where) {
  std::map<std::string, std::string> m;
  if (!n) return m;
  if (!n.IsMap()) throw InvalidInput(where + " must be a mapping of names to values");
  for (const auto& kv : n) m[kv.first.as<std::string>()] = kv.second.as<std::string>();
  return m;
}

}  // namespace

LaunchFile parse(std::istream& in, const std::string& origin, const std::map<std::string, std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(origin + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw InvalidInput(origin + ": a launch file is a mapping with 'processes'");
  LaunchFile f;
  try {
    f.name = root["name"] ? root["name"].as<std::string>() : origin;
    f.args = string_map(root["args"], origin + ": args");
    for (const auto& [k, v] : overrides) {
      if (!f.args.count(k)) throw InvalidInput(origin + ": --set " + k + ": the launch file has no argument '" + k + "'");
      f.args[k] = v;
    }
    for (auto& [k, v] : string_map(root["environment"], origin + ": environment")) {
      f.environment[k] = substitute(v, f.args, origin + ": environment " + k);
    }
    const YAML::Node procs = root["processes"];
    if (!procs || !procs.IsSequence() || procs.size() == 0) throw InvalidInput(origin + ": 'processes' must be a non-empty list");
    for (size_t i = 0; i < procs.size(); ++i) {
      const YAML::Node p = procs[i];
      const std::string where = origin + ": processes[" + std::to_string(i) + "]";
      if (!p.IsMap() || !p["command"]) throw InvalidInput(where + " needs a 'command'");
      Process pr;
      pr.command = substitute(p["command"].as<std::string>(), f.args, where);
      pr.name = p["name"] ? p["name"].as<std::string>() : pr.command;
      if (p["args"]) {
        if (!p["args"].IsSequence()) throw InvalidInput(where + ": 'args' must be a list");
        for (const auto& a : p["args"]) pr.args.push_back(substitute(a.as<std::string>(), f.args, where + " (" + pr.name + ")"));
      }
      for (auto& [k, v] : string_map(p["environment"], where + ": environment")) pr.environment[k] = substitute(v, f.args, where);
      pr.delay_s = p["delay"] ? p["delay"].as<double>() : 0.0;
      if (pr.delay_s < 0 || pr.delay_s > 600) throw InvalidInput(where + ": delay must be 0..600 s");
      pr.required = p["required"] ? p["required"].as<bool>() : true;
      for (const auto& other : f.processes) {
        if (other.name == pr.name) throw InvalidInput(where + ": two processes are named '" + pr.name + "'");
      }
      f.processes.push_back(std::move(pr));
    }
  } catch (const YAML::Exception& e) {
    throw InvalidInput(origin + ": " + e.what());
  }
  return f;
}

LaunchFile parse_file(const std::string& path, const std::map<std::string, std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open launch file '" + path + "'");
  return parse(in, path, overrides);
}

}  // namespace tactile::launch
