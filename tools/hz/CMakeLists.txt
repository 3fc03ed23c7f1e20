tactile_executable(tactile-hz SOURCES main.cpp DEPS tactile::rawdds tactile::cli)
