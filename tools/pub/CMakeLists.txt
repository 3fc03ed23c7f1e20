tactile_executable(tactile-pub SOURCES main.cpp DEPS tactile::rawdds tactile::dds tactile::typesys tactile::cli yaml-cpp)
