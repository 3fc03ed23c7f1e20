#pragma once
// The project's IDL files, embedded at build time (see cmake/TactileIdlEmbed.cmake).
#include <string_view>
#include <vector>

namespace tactile::idl {

struct EmbeddedFile {
  std::string_view path;  ///< relative to idl/, e.g. "tactile_msgs/msg/ContactEvent.idl"
  std::string_view text;  ///< the file's contents
};

/// Every IDL file of the project, dependencies before the files that include them.
const std::vector<EmbeddedFile>& embedded_files();

}  // namespace tactile::idl
