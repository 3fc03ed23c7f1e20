#include "tactile/typesys/schema.hpp"

#include <algorithm>
#include <functional>
#include <set>

namespace tactile::typesys {

std::string msg_definition(const StructType& type) {
  std::string out;
  for (const Member& m : type.members()) out += m.msg_type() + " " + m.name + "\n";
  return out;
}

std::string ros2msg_schema(const StructType& type) {
  // Same traversal as rosbag2's LocalMessageDefinitionSource: for each type, its dependencies as a sorted
  // set of .msg names, each appended (with its own dependencies right after it) the first time it is seen.
  std::set<std::string> seen;
  std::function<std::string(const StructType&)> append = [&](const StructType& t) {
    std::string result = msg_definition(t);
    std::vector<const StructType*> deps = t.direct_dependencies();
    std::sort(deps.begin(), deps.end(),
              [](const StructType* a, const StructType* b) { return a->msg_name() < b->msg_name(); });
    for (const StructType* d : deps) {
      if (!seen.insert(d->msg_name()).second) continue;
      result += "\n";
      result += std::string(80, '=') + "\n";
      result += "MSG: " + d->msg_name() + "\n";
      result += append(*d);
    }
    return result;
  };
  return append(type);
}

}  // namespace tactile::typesys
