tactile_executable(tactile-mcap SOURCES main.cpp DEPS tactile::mcap tactile::cli)
