if(TACTILE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  tactile_executable(nn_bench SOURCES nn_bench.cpp DEPS tactile::nn benchmark::benchmark)
  target_compile_definitions(nn_bench PRIVATE TACTILE_MODELS_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/models")
  target_include_directories(nn_bench PRIVATE ${PROJECT_SOURCE_DIR}/common/nn/src)  # gemm.hpp
  target_link_libraries(nn_bench PRIVATE Eigen3::Eigen)
endif()
