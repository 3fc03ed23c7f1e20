# tactile::typesys - dynamic types: the IDL subset parser and registry of every project type, dynamic CDR
# (XCDR1 LE/BE) decode/encode, YAML/JSON text and ros2msg schemas, for tools that handle any topic. No DDS.
tactile_library(typesys
  SOURCES src/types.cpp src/names.cpp src/registry.cpp src/value.cpp src/cdr.cpp src/print.cpp src/schema.cpp
  PUBLIC_DEPS tactile::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS tactile::idl_text)
