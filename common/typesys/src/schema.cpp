#include "tactile/typesys/schema.hpp"

#include <algorithm>
#include <functional>
#include <set>

namespace tactile::typesys {

namespace {
void append_comment(std::string& out, const std::vector<std::string>& lines) {
  for (const std::string& l : lines) {
    // One comment line per line of text; a line break inside would start a field line.
    std::string clean = l;
    for (char& c : clean)
      if (c == '\n' || c == '\r') c = ' ';
    out += clean.empty() ? "#\n" : "# " + clean + "\n";
  }
}
}  // namespace

std::string msg_definition(const StructType& type, const SchemaOptions& options) {
  std::string out;
  if (options.comments && !type.comment().empty()) {
    append_comment(out, type.comment());
    out += "\n";
  }
  for (const Member& m : type.members()) {
    if (options.comments) append_comment(out, m.comment);
    out += m.msg_type() + " " + m.name + "\n";
  }
  return out;
}

std::string ros2msg_schema(const StructType& type, const SchemaOptions& options) {
  // Same traversal as rosbag2's LocalMessageDefinitionSource: for each type, its dependencies as a sorted
  // set of .msg names, each appended (with its own dependencies right after it) the first time it is seen.
  std::set<std::string> seen;
  std::function<std::string(const StructType&)> append = [&](const StructType& t) {
    std::string result = msg_definition(t, options);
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
