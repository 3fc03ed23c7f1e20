tactile_executable(tactile-topics SOURCES main.cpp DEPS tactile::rawdds tactile::cli)
