tactile_add_test(tracking_interpolate_test SOURCES test_interpolate.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
# The same tests over the interpolator compiled with assertions on (Eigen's size checks): a block assignment of the
# wrong shape is silent in a Release build (it read past a matrix, and crashed tactile-dataset -j 2 once in
# 7000 episodes). The object here is linked before the library's, so the tests run the checked one.
tactile_add_test(tracking_interpolate_checked_test
                 SOURCES test_interpolate.cpp ${PROJECT_SOURCE_DIR}/common/tracking/src/interpolate.cpp
                 LIBS tactile::tracking Eigen3::Eigen LABELS unit TIMEOUT 120)
target_compile_options(tracking_interpolate_checked_test PRIVATE -UNDEBUG)
tactile_add_test(tracking_visualize_test SOURCES test_visualize.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
tactile_add_test(tracking_localise_test SOURCES test_localise.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
tactile_add_test(tracking_stages_test SOURCES test_stages.cpp LIBS tactile::tracking LABELS unit TIMEOUT 120)
tactile_add_test(tracking_tracker_test SOURCES test_tracker.cpp LIBS tactile::tracking LABELS unit TIMEOUT 120)
tactile_add_test(tracking_kernels_test SOURCES test_kernels.cpp LIBS tactile::tracking Eigen3::Eigen LABELS unit TIMEOUT 60)
if(TARGET tactile::sim)
  tactile_add_test(tracking_sim_acceptance_test SOURCES test_sim_acceptance.cpp LIBS tactile::tracking tactile::sim
                   LABELS unit TIMEOUT 300)
endif()
if(TARGET tactile-track)
  tactile_add_test(tracking_tool_test SOURCES test_track_tool.cpp LABELS unit TIMEOUT 180)
  add_dependencies(tracking_tool_test tactile-track)
endif()
# On real footage (../shared/data/real; skipped where it is absent): see the file.
find_package(OpenCV QUIET COMPONENTS features2d video videoio)
if(TARGET opencv_features2d AND TARGET opencv_video)
  tactile_add_test(tracking_real_footage_test SOURCES test_real_footage.cpp
                   LIBS tactile::tracking opencv_features2d opencv_video opencv_videoio yaml-cpp LABELS unit TIMEOUT 900)
  target_compile_definitions(tracking_real_footage_test PRIVATE TACTILE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
endif()
