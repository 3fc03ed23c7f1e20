# Renderer throughput (run by hand; never part of a test's outcome).
if(TACTILE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  tactile_executable(bench_sim SOURCES bench_sim.cpp DEPS tactile::sim benchmark::benchmark)
endif()
