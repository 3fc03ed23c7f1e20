# tactile::nn - Eigen inference of the trained networks and their model file format. The services link this,
# never libtorch (training is in tools/train).
tactile_library(nn
  SOURCES src/model_file.cpp src/layers.cpp src/gemm.cpp src/models.cpp
  PUBLIC_DEPS tactile::core
  PRIVATE_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
