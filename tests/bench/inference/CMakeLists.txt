# Inference benchmark (forward time of the service steps; end-to-end latency through DDS), run by hand.
if(TACTILE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  tactile_executable(inference_bench SOURCES inference_bench.cpp
                     DEPS tactile::forecast tactile::dds benchmark::benchmark)
  target_compile_definitions(inference_bench PRIVATE TACTILE_MODELS_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/models")
  add_dependencies(inference_bench tactile-classifier tactile-predictor)
endif()
