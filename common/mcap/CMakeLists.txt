# tactile::mcap - MCAP files (https://mcap.dev/spec): chunked, compressed (zstd, lz4), indexed writing with
# crash-safe time-based chunk closing and split files; sequential and indexed reading with CRC checks;
# recovery of truncated files. No DDS inside.
tactile_library(mcap
  SOURCES src/records.cpp src/compression.cpp src/writer.cpp src/rolling.cpp src/reader.cpp src/recover.cpp src/player.cpp src/ros2.cpp
  PUBLIC_DEPS tactile::core
  PRIVATE_DEPS yaml-cpp PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB Threads::Threads)
