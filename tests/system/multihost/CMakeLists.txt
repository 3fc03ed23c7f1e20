# Several machines simulated with network namespaces on a private bridge.
tactile_add_test(system_three_hosts OWN_NETWORK LABELS system TIMEOUT 120
  COMMAND ${PROJECT_SOURCE_DIR}/tests/tools/multihost three 3 ${CMAKE_CURRENT_SOURCE_DIR}/three_hosts.sh
          ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
