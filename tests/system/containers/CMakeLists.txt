# Containerised integration tests (rootful podman, host file system as an overlay, private internal network).
tactile_add_test(system_tools_in_containers OWN_NETWORK LABELS system TIMEOUT 180
  COMMAND ${PROJECT_SOURCE_DIR}/tests/tools/containers tools ${CMAKE_CURRENT_SOURCE_DIR}/tools_in_containers.sh
          ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
