# Detect + track + interpolate benchmark against the authors' method (run by hand: bin/bench_tracking).
if(TACTILE_BUILD_BENCHMARKS AND TARGET tactile::sim)
  find_package(benchmark QUIET)
  find_package(OpenCV QUIET COMPONENTS features2d)
  if(benchmark_FOUND AND TARGET opencv_features2d)
    tactile_executable(bench_tracking SOURCES bench_tracking.cpp
                       DEPS tactile::tracking tactile::sim benchmark::benchmark opencv_features2d)
  endif()
endif()
# Sub-pixel localisation estimators compared on simulated frames (run by hand: bin/loc_tracking [320|640] [episodes per class]).
if(TARGET tactile::sim)
  tactile_executable(loc_tracking SOURCES loc_tracking.cpp DEPS tactile::tracking tactile::sim Eigen3::Eigen)
endif()
# Per-episode tracking scores on simulated episodes (run by hand: bin/sim_tracking 640|320 PER_CLASS [auto|PROFILE] [slip]).
if(TARGET tactile::sim)
  tactile_executable(sim_tracking SOURCES sim_tracking.cpp DEPS tactile::tracking tactile::sim opencv_imgcodecs)
endif()
# The tracker on real footage (run by hand: bin/real_tracking fingervision|gelsight ..., see the file).
find_package(OpenCV QUIET COMPONENTS features2d video)
if(TARGET opencv_features2d AND TARGET opencv_video)
  tactile_executable(real_tracking SOURCES real_tracking.cpp
                     DEPS tactile::tracking opencv_features2d opencv_video opencv_videoio opencv_imgcodecs yaml-cpp)
  target_compile_definitions(real_tracking PRIVATE TACTILE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
endif()
