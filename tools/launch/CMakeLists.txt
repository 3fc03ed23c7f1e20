tactile_executable(tactile-launch SOURCES main.cpp DEPS tactile::launch tactile::cli)
