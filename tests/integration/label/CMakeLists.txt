tactile_add_test(label_scripted_xvfb DDS LABELS integration TIMEOUT 180
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/label.sh ${CMAKE_BINARY_DIR}/bin)
