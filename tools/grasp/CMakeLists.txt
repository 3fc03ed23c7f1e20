# tactile-grasp: the paper's grasping experiments (Table 3, weights) on the simulated gripper.
tactile_executable(tactile-grasp SOURCES main.cpp plot.cpp processes.cpp
  DEPS tactile::grasp tactile::dds tactile::cli opencv_imgproc opencv_imgcodecs)
