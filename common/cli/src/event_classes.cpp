#include "tactile/cli/event_classes.hpp"

#include "tactile/core/error.hpp"

namespace tactile::cli {

std::vector<EventClass> event_classes(const std::vector<std::string>& names, const std::string& option) {
  std::vector<EventClass> out;
  for (const auto& n : names) {
    if (n == "all") {
      for (int c = 0; c < kNumEventClasses; ++c) out.push_back(static_cast<EventClass>(c));
      continue;
    }
    const auto c = event_from_name(n);
    if (!c) {
      std::string known;
      for (auto k : kEventNames) {
        known += ' ';
        known += k;
      }
      throw InvalidInput(option + " '" + n + "' is not a class (all," + known + ", or an id 0-6)");
    }
    out.push_back(*c);
  }
  return out;
}

}  // namespace tactile::cli
