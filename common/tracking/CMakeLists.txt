# tactile::tracking - camera frames -> markers -> 30x30 displacement fields, and their pictures.
# OpenCV + Eigen + tactile::core; no DDS. The stages (docs/tracking.md): marker model and calibration, detection,
# lattice, reference, frame-to-frame tracking, consistency, hole filling, interpolation; sensor profiles (YAML).
tactile_library(tracking
  SOURCES src/grid.cpp src/interpolate.cpp src/visualize.cpp src/detector.cpp src/kernels.cpp src/tracker.cpp
          src/pipeline.cpp src/marker_model.cpp src/detection.cpp src/lattice.cpp src/calibrate.cpp src/profile.cpp
          src/local_fit.cpp src/marker_set.cpp src/reference.cpp src/frame_tracking.cpp src/consistency.cpp
          src/fill.cpp src/adoption.cpp src/wide_search.cpp
  PUBLIC_DEPS tactile::core opencv_core opencv_imgproc
  PRIVATE_DEPS Eigen3::Eigen yaml-cpp)
target_compile_definitions(tactile_tracking PRIVATE TACTILE_SOURCE_PROFILES="${PROJECT_SOURCE_DIR}/deploy/profiles")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tactile/profiles
        COMPONENT runtime OPTIONAL)
