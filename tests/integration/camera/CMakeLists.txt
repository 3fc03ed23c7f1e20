tactile_add_test(camera_service_dds SOURCES service_test.cpp LIBS tactile::camera_service DDS
  LABELS integration TIMEOUT 120)
tactile_add_test(camera_sim_live_pub SOURCES live_test.cpp LIBS tactile::dds tactile::tracking DDS
  LABELS integration TIMEOUT 120)
tactile_add_test(camera_streams_echo_hz DDS LABELS integration TIMEOUT 180
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/streams.sh ${CMAKE_BINARY_DIR}/bin)
