tactile_executable(tactile-echo SOURCES main.cpp DEPS tactile::rawdds tactile::typesys tactile::cli)
