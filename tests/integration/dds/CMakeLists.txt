add_executable(field-sink field_sink.cpp)
target_link_libraries(field-sink PRIVATE tactile::dds CLI11::CLI11)
add_executable(bad-publisher bad_publisher.cpp)
target_link_libraries(bad-publisher PRIVATE tactile::rawdds)
tactile_add_test(dds_bad_messages_dropped_and_counted DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_messages.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/bin)
tactile_add_test(tools_topics_echo_hz_both_vendors DDS LABELS integration TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/echo_tools.sh ${CMAKE_BINARY_DIR}/bin)
