# tactile-label: hand-labelled data collection (the paper's method) with an OpenCV window.
add_library(tactile_label_core STATIC labeller.cpp)
target_include_directories(tactile_label_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tactile_label_core PUBLIC tactile::core tactile::dataset)
tactile_target_warnings(tactile_label_core)
tactile_executable(tactile-label SOURCES main.cpp
  DEPS tactile_label_core tactile::camera_service tactile::tracking tactile::dds tactile::cli
       opencv_highgui opencv_imgproc opencv_imgcodecs)
