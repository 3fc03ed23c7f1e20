# The camera sensor service: library camera_service (sources, pacing, DDS service) + tactile-camera.
tactile_library(camera_service
  SOURCES src/source.cpp src/runner.cpp src/service.cpp
  PUBLIC_DEPS tactile::core tactile::dds tactile::sim ${OpenCV_LIBS}
  PRIVATE_DEPS yaml-cpp tactile::tracking)
tactile_executable(tactile-camera SOURCES main.cpp DEPS tactile::camera_service tactile::cli)
