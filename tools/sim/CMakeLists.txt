# tactile-sim: contact sheets and videos of the FingerVision simulator.
tactile_executable(tactile-sim SOURCES main.cpp pictures.cpp
  DEPS tactile::sim tactile::tracking tactile::cli opencv_imgcodecs opencv_videoio)
