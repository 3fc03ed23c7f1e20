#include "tactile/cli/event_classes.hpp"

#include "tactile/core/error.hpp"

namespace tactile::cli {

std::vector<EventClass> event_classes(const std::vector<std::string>& names, const std::string& option) {
  std::vector<EventClass> out;
  for (const auto& n : names) {
    const auto named = classes_named(n);
    if (named.empty()) throw InvalidInput(option + " '" + n + "' is not a class (" + class_word_choices() + ")");
    out.insert(out.end(), named.begin(), named.end());
  }
  return out;
}

}  // namespace tactile::cli
