# tactile-grasp: the paper's grasping experiments (Table 3, weights) on the simulated gripper, with the
# ground-truth stand-in or the learned perception (in this process, or the service processes over DDS).
tactile_executable(tactile-grasp SOURCES main.cpp plot.cpp processes.cpp learned_source.cpp
  DEPS tactile::grasp tactile::forecast tactile::tracking tactile::sim tactile::dds tactile::cli
       opencv_imgproc opencv_imgcodecs)
