# The grasp orchestrator service: library orchestrator_service (DDS edge of tactile::grasp::GraspController) +
# tactile-orchestrator.
tactile_library(orchestrator_service
  SOURCES src/service.cpp
  PUBLIC_DEPS tactile::core tactile::dds tactile::grasp)
tactile_executable(tactile-orchestrator SOURCES main.cpp DEPS tactile::orchestrator_service tactile::cli)
