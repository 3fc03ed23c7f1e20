# tactile-displacement: images -> tracked markers -> DisplacementField per sensor (docs/tracking.md).
tactile_library(displacement_service
  SOURCES src/displacement.cpp
  PUBLIC_DEPS tactile::tracking tactile::dds)
tactile_executable(tactile-displacement SOURCES main.cpp DEPS tactile::displacement_service tactile::cli)
