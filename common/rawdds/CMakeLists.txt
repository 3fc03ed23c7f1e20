# tactile::rawdds - Cyclone DDS for tools that must handle any topic byte-exactly (record, replay, echo, hz,
# topics) and for the cross-vendor tests: serialized samples in and out through a raw sertype, discovery of
# endpoints from the builtin topics, and typed access to the project's types with their ROS 2 wire names.
tactile_library(rawdds
  SOURCES src/raw_sertype.cpp src/rawdds.cpp src/discovery.cpp src/typed.cpp src/subscribe.cpp
  PUBLIC_DEPS tactile::core tactile::msgs_cyclone CycloneDDS::ddsc)
