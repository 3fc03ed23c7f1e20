# tactile::cli - what every program's main() shares: option parsing conventions and the mapping of errors to
# exit codes (0 ok, 1 runtime failure, 2 bad usage or bad input), with one clear message on stderr.
tactile_library(cli SOURCES src/main.cpp src/event_classes.cpp PUBLIC_DEPS tactile::core CLI11::CLI11)
