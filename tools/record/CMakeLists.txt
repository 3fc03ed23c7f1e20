# tactile record: the recorder library (topic discovery and selection, raw samples to MCAP; DDS behind the
# Bus interface, Cyclone by default) and the thin main.
tactile_library(recorder SOURCES src/recorder.cpp src/cyclone_bus.cpp
  PUBLIC_DEPS tactile::mcap
  PRIVATE_DEPS tactile::rawdds tactile::typesys)
tactile_executable(tactile-record SOURCES main.cpp DEPS tactile::recorder tactile::cli)
