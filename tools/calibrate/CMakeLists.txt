# tactile-calibrate: a sensor's marker model measured on its footage, written as a sensor profile.
tactile_executable(tactile-calibrate SOURCES main.cpp
  DEPS tactile::tracking tactile::cli CLI11::CLI11 opencv_videoio opencv_imgcodecs)
