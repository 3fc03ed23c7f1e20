# tactile::sim - the FingerVision simulator: sensor models, contact mechanics, camera rendering with
# ground truth, and scripted episodes of the 7 contact-event classes. No DDS.
tactile_library(sim
  SOURCES src/sensor.cpp src/contact.cpp src/objects.cpp src/scene.cpp src/simulator.cpp src/episode.cpp
  PUBLIC_DEPS tactile::core opencv_core opencv_imgproc
  PRIVATE_DEPS)
target_include_directories(tactile_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The per-pixel loops of the renderer are hot: let the compiler vectorise them.
set_source_files_properties(src/scene.cpp src/simulator.cpp PROPERTIES COMPILE_OPTIONS "-O3")
