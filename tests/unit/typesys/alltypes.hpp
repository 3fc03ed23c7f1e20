#pragma once
// The test-only type typesys_test/msg/AllTypes (tests/unit/typesys/idl), parsed from its IDL files.
#include <fstream>
#include <sstream>

#include "tactile/typesys/registry.hpp"

namespace tactile::typesys::test {

inline const TypeRegistry& alltypes_registry() {
  static const TypeRegistry reg = [] {
    std::vector<IdlSource> files;
    for (const char* f :
         {"typesys_test/msg/Inner.idl", "typesys_test/msg/AllTypes.idl", "typesys_test/msg/StringArray.idl"}) {
      std::ifstream in(std::string(TYPESYS_TEST_IDL_DIR) + "/" + f);
      std::stringstream text;
      text << in.rdbuf();
      files.push_back({f, text.str()});
    }
    return TypeRegistry::from_idl(files);
  }();
  return reg;
}

}  // namespace tactile::typesys::test
