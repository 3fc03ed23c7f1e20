tactile_executable(tactile-info SOURCES main.cpp DEPS tactile::mcap tactile::dataset tactile::cli)
