# All build options of the project, with their defaults.
option(TACTILE_BUILD_TESTS "Build the test suite (GoogleTest, ctest labels unit/integration/interop/system)" ON)
option(TACTILE_BUILD_BENCHMARKS "Build the Google Benchmark programs under bench/ folders" ON)
option(TACTILE_WITH_TORCH "Build the training tools against libtorch (tools only; services never link it)" ON)
option(TACTILE_WERROR "Treat compiler warnings as errors" OFF)
set(TACTILE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. 'address,undefined' or 'thread' (empty: none)")

if(TACTILE_SANITIZE)
  add_compile_options(-fsanitize=${TACTILE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${TACTILE_SANITIZE})
endif()
