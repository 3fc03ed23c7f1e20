# tactile::grasp - the paper's grasping system without DDS: a parallel-gripper + object model (Robotiq 2F-85
# with FingerVision pads, friction, partial and gross slip, weights), the grasp orchestrator state machine, a
# ground-truth stand-in event source and the in-process experiments.
tactile_library(grasp
  SOURCES src/world.cpp src/controller.cpp src/events.cpp src/experiment.cpp
  PUBLIC_DEPS tactile::core tactile::sim)
