# tactile::tracking - camera frames -> markers -> 30x30 displacement fields, and their pictures.
# OpenCV + Eigen + tactile::core; no DDS.
tactile_library(tracking
  SOURCES src/grid.cpp src/interpolate.cpp src/visualize.cpp src/detector.cpp src/kernels.cpp src/tracker.cpp src/pipeline.cpp
  PUBLIC_DEPS tactile::core opencv_core opencv_imgproc
  PRIVATE_DEPS Eigen3::Eigen)
