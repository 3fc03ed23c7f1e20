tactile_executable(tactile-replay SOURCES main.cpp DEPS tactile::mcap tactile::rawdds tactile::typesys tactile::cli)
