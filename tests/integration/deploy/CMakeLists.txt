# The deployment profiles under deploy/ are exercised, each in a private network namespace.
tactile_add_test(deploy_profile_loopback DDS LABELS integration TIMEOUT 60
  ENVIRONMENT TACTILE_NETNS_MULTICAST=0   # loopback without multicast: discovery must be unicast
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/profiles.sh ${CMAKE_BINARY_DIR}/bin
          ${PROJECT_SOURCE_DIR}/deploy/fastdds/loopback.xml ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml)
tactile_add_test(deploy_profile_udp_only DDS LABELS integration TIMEOUT 60
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/profiles.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}/deploy/fastdds/udp-only.xml "")
# Every launch file under deploy/launch expands to programs that exist; the real-sensor launch file runs the
# perception end to end on a video file standing in for the camera.
tactile_add_test(deploy_launch_files DDS LABELS integration TIMEOUT 180
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launch_files.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
