# tactile-eval: the paper's Tables 1 and 2 and figures for trained models. Runs the networks with tactile::nn
# (Eigen, like the services), so it needs no libtorch.
add_library(tactile_eval_metrics STATIC src/metrics.cpp)
add_library(tactile::eval_metrics ALIAS tactile_eval_metrics)
target_include_directories(tactile_eval_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tactile_eval_metrics PUBLIC tactile::core)
tactile_target_warnings(tactile_eval_metrics)

tactile_executable(tactile-eval SOURCES main.cpp
  DEPS tactile::eval_metrics tactile::nn tactile::dataset CLI11::CLI11 opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(tactile-eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
