# Benchmarks of recording and replay, run by hand (see docs/recording.md for the figures seen).
if(TACTILE_BUILD_BENCHMARKS)
  tactile_executable(tactile-bench-mcap-record SOURCES record_bench.cpp
                     DEPS tactile::mcap tactile::rawdds tactile::sim CLI11::CLI11)
  add_dependencies(tactile-bench-mcap-record tactile-record)
endif()
if(TACTILE_BUILD_BENCHMARKS)
  tactile_executable(tactile-bench-mcap-replay SOURCES replay_bench.cpp
                     DEPS tactile::mcap tactile::rawdds tactile::sim CLI11::CLI11)
endif()
if(TACTILE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  tactile_executable(tactile-bench-mcap-writer SOURCES writer_bench.cpp
                     DEPS tactile::mcap tactile::sim benchmark::benchmark)
endif()
