# tactile: the git-style front door. `tactile <verb> ...` runs tactile-<verb> from the same folder (or PATH).
tactile_executable(tactile SOURCES main.cpp DEPS tactile::core)
