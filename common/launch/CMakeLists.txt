# tactile::launch - launch files (YAML: processes, arguments, environment, readiness) and a supervisor that
# starts them, prefixes their output, forwards signals and stops them all together.
tactile_library(launch SOURCES src/launch_file.cpp src/supervisor.cpp PUBLIC_DEPS tactile::core PRIVATE_DEPS yaml-cpp)
