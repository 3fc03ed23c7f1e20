# Real processes on DDS, isolated domain and network namespace.
tactile_add_test(grasp_gripper_service DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gripper_service.sh ${CMAKE_BINARY_DIR}/bin)
tactile_add_test(grasp_orchestrator_service DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/orchestrator_service.sh ${CMAKE_BINARY_DIR}/bin)
