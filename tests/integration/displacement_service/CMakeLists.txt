tactile_add_test(displacement_service_pipeline DDS LABELS integration TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/service.sh ${CMAKE_BINARY_DIR}/bin)
