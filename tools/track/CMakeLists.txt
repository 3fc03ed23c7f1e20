# tactile-track: offline tracking of a video into fields (authors' CSV), HSV output, live view.
tactile_executable(tactile-track SOURCES main.cpp
  DEPS tactile::tracking tactile::dataset tactile::sim tactile::cli CLI11::CLI11 opencv_videoio opencv_highgui opencv_imgcodecs)
