# tactile::dataset - labelled windows of displacement fields on disk (docs/dataset-format.md), and the
# authors' CSV layout. No DDS, no torch.
tactile_library(dataset
  SOURCES src/dataset.cpp src/csv.cpp
  PUBLIC_DEPS tactile::core
  PRIVATE_DEPS PkgConfig::ZSTD ZLIB::ZLIB)
