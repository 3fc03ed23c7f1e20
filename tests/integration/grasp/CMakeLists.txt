# Real processes on DDS, isolated domain and network namespace.
tactile_add_test(grasp_gripper_service DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gripper_service.sh ${CMAKE_BINARY_DIR}/bin)
tactile_add_test(grasp_orchestrator_service DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/orchestrator_service.sh ${CMAKE_BINARY_DIR}/bin)
tactile_add_test(grasp_orchestrator_auto_start DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/orchestrator_auto_start.sh ${CMAKE_BINARY_DIR}/bin)
# The learned path in one process: simulated FingerVision images -> tracking -> the shipped LSTM and
# PixelMotionNet -> the orchestrator's state machine -> the gripper model.
tactile_add_test(grasp_learned_in_process LABELS integration TIMEOUT 300
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/learned_in_process.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}/models)
# The experiments on the real processes (tactile-gripper --truth-events + tactile-orchestrator over DDS).
tactile_add_test(grasp_processes_truth DDS LABELS integration TIMEOUT 240
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/processes_truth.sh ${CMAKE_BINARY_DIR}/bin)
