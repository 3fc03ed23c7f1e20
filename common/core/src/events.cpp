#include "tactile/core/events.hpp"

#include <charconv>

namespace tactile {

std::string_view event_name(EventClass c) {
  const auto i = static_cast<size_t>(c);
  return i < kEventNames.size() ? kEventNames[i] : std::string_view("unknown");
}

std::optional<EventClass> event_from_name(std::string_view name) {
  for (size_t i = 0; i < kEventNames.size(); ++i) {
    if (kEventNames[i] == name) return static_cast<EventClass>(i);
  }
  int id = -1;
  const auto [p, ec] = std::from_chars(name.data(), name.data() + name.size(), id);
  if (ec == std::errc() && p == name.data() + name.size() && is_event_id(id)) return static_cast<EventClass>(id);
  return std::nullopt;
}

std::vector<EventClass> classes_named(std::string_view word) {
  std::vector<EventClass> out;
  if (word == "all") {
    for (int c = 0; c < kNumEventClasses; ++c) out.push_back(static_cast<EventClass>(c));
  } else if (const auto c = event_from_name(word)) {
    out.push_back(*c);
  }
  return out;
}

std::string class_word_choices() {
  std::string s = "all,";
  for (auto k : kEventNames) {
    s += ' ';
    s += k;
  }
  return s + ", or an id 0-6";
}

}  // namespace tactile
