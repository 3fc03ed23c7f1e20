tactile_add_test(nn_model_file_test SOURCES model_file_test.cpp LIBS tactile::nn LABELS unit TIMEOUT 60)
# The convolutions' AVX2 + FMA product against Eigen's (common/nn/src/gemm.hpp).
tactile_add_test(nn_gemm_test SOURCES gemm_test.cpp LIBS tactile::nn Eigen3::Eigen LABELS unit TIMEOUT 60)
target_include_directories(nn_gemm_test PRIVATE ${PROJECT_SOURCE_DIR}/common/nn/src)
# The same program on the portable product (as on a CPU without AVX2).
tactile_add_test(nn_gemm_portable_test COMMAND $<TARGET_FILE:nn_gemm_test> LABELS unit TIMEOUT 60
  ENVIRONMENT TACTILE_SIMD=portable)
tactile_add_test(nn_eval_metrics_test SOURCES eval_metrics_test.cpp LIBS tactile::eval_metrics LABELS unit TIMEOUT 30)
if(TACTILE_WITH_TORCH)
  tactile_add_test(nn_parity_test SOURCES parity_test.cpp
    LIBS tactile::train_nets tactile::nn tactile::dataset LABELS unit TIMEOUT 120)
  # Parity on the portable convolution product too (Eigen's, as on a CPU without AVX2; common/nn/src/gemm.hpp).
  tactile_add_test(nn_parity_portable_test COMMAND $<TARGET_FILE:nn_parity_test> LABELS unit TIMEOUT 120
    ENVIRONMENT TACTILE_SIMD=portable)
  # The same parity tests over the Eigen layers and networks compiled with assertions on (Eigen's size checks): a
  # block of the wrong shape is silent in a Release build (one such read past a matrix crashed the interpolator).
  tactile_add_test(nn_parity_checked_test
    SOURCES parity_test.cpp ${PROJECT_SOURCE_DIR}/common/nn/src/layers.cpp ${PROJECT_SOURCE_DIR}/common/nn/src/gemm.cpp
      ${PROJECT_SOURCE_DIR}/common/nn/src/models.cpp
    LIBS tactile::train_nets tactile::nn tactile::dataset Eigen3::Eigen LABELS unit TIMEOUT 180)
  target_compile_options(nn_parity_checked_test PRIVATE -UNDEBUG)
  tactile_add_test(nn_train_test SOURCES train_test.cpp LIBS tactile::train tactile::nn LABELS unit TIMEOUT 180)
endif()
