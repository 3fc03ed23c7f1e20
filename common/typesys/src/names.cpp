#include "tactile/typesys/names.hpp"

#include <cctype>
#include <vector>

#include "tactile/core/error.hpp"

namespace tactile::typesys {
namespace {

bool valid_identifier(std::string_view s) {
  if (s.empty()) return false;
  const auto c0 = static_cast<unsigned char>(s[0]);
  if (!(std::isalpha(c0) || c0 == '_')) return false;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || c == '_')) return false;
  }
  return true;
}

std::vector<std::string_view> split(std::string_view s, std::string_view sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = s.find(sep, start);
    if (pos == std::string_view::npos) {
      parts.push_back(s.substr(start));
      return parts;
    }
    parts.push_back(s.substr(start, pos - start));
    start = pos + sep.size();
  }
}

// A name in canonical parts: modules and the type name, e.g. {"pkg", "msg", "Type"}.
struct Parts {
  NameForm form;
  std::vector<std::string_view> scope;
  std::string_view name;
};

std::optional<Parts> parse(std::string_view text) {
  if (text.empty()) return std::nullopt;
  const bool slashes = text.find('/') != std::string_view::npos;
  const bool colons = text.find("::") != std::string_view::npos;
  if (slashes && colons) return std::nullopt;
  Parts p{};
  std::vector<std::string_view> parts;
  if (slashes) {
    parts = split(text, "/");
    p.form = NameForm::kRos;
    if (parts.size() == 2) parts.insert(parts.begin() + 1, std::string_view("msg"));
  } else {
    if (text.substr(0, 2) == "::") text.remove_prefix(2);
    parts = split(text, "::");
    p.form = NameForm::kIdl;
    if (parts.size() >= 2 && parts[parts.size() - 2] == "dds_") {
      std::string_view last = parts.back();
      if (last.size() < 2 || last.back() != '_') return std::nullopt;
      last.remove_suffix(1);
      parts.erase(parts.end() - 2);
      parts.back() = last;
      p.form = NameForm::kDds;
    }
  }
  if (parts.size() < 2) return std::nullopt;
  for (auto part : parts)
    if (!valid_identifier(part) || part == "dds_") return std::nullopt;
  p.name = parts.back();
  parts.pop_back();
  p.scope = std::move(parts);
  return p;
}

Parts parse_or_throw(std::string_view text) {
  auto p = parse(text);
  if (!p)
    throw InvalidInput("'" + std::string(text) +
                       "' is not a message type name (expected pkg/msg/Type, pkg::msg::Type or "
                       "pkg::msg::dds_::Type_)");
  return *p;
}

std::string join(const std::vector<std::string_view>& parts, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) out += sep;
    out += parts[i];
  }
  return out;
}

}  // namespace

std::optional<NameForm> name_form(std::string_view name) {
  auto p = parse(name);
  if (!p) return std::nullopt;
  return p->form;
}

std::string to_ros_name(std::string_view name) {
  const Parts p = parse_or_throw(name);
  return join(p.scope, "/") + "/" + std::string(p.name);
}

std::string to_idl_name(std::string_view name) {
  const Parts p = parse_or_throw(name);
  return join(p.scope, "::") + "::" + std::string(p.name);
}

std::string to_dds_name(std::string_view name) {
  const Parts p = parse_or_throw(name);
  return join(p.scope, "::") + "::dds_::" + std::string(p.name) + "_";
}

}  // namespace tactile::typesys
