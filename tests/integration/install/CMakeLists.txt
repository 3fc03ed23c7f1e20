# find_package(tactile) from an installed prefix: install, build a consumer, run it (docs/install.md).
tactile_add_test(install_find_package LABELS integration TIMEOUT 300
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
