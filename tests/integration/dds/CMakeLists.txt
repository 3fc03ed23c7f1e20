add_executable(field-sink field_sink.cpp)
target_link_libraries(field-sink PRIVATE tactile::dds CLI11::CLI11)
add_executable(bad-publisher bad_publisher.cpp)
target_link_libraries(bad-publisher PRIVATE tactile::rawdds)
tactile_add_test(dds_bad_messages_dropped_and_counted DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_messages.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/bin)
tactile_add_test(tools_topics_echo_hz_both_vendors DDS LABELS integration TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/echo_tools.sh ${CMAKE_BINARY_DIR}/bin)
# Camera-sized image streams counted per frame (the Fast DDS image loss, docs/dds.md); the comparison with a
# Cyclone reader is run by hand: tests/bench/dds/image_loss.sh.
add_executable(image-stream image_stream.cpp)
target_link_libraries(image-stream PRIVATE tactile::dds tactile::rawdds CLI11::CLI11 opencv_core)
tactile_add_test(dds_sensor_images_delivered DDS LABELS integration TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/image_delivery.sh ${CMAKE_BINARY_DIR}/bin)
