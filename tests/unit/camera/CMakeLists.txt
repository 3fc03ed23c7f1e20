tactile_add_test(camera_sources_unit SOURCES sources_test.cpp runner_test.cpp
  LIBS tactile::camera_service tactile::tracking opencv_videoio opencv_imgcodecs LABELS unit TIMEOUT 120)
tactile_add_test(label_core_unit SOURCES label_test.cpp LIBS tactile_label_core LABELS unit TIMEOUT 60)
