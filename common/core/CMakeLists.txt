# tactile::core - plain types and plumbing every part shares: fields, event classes, errors, time,
# logging, progress bars, shutdown on signals. No DDS, no OpenCV.
tactile_library(core
  SOURCES src/events.cpp src/progress.cpp src/shutdown.cpp src/time.cpp src/log.cpp src/parse.cpp src/simd.cpp
  PUBLIC_DEPS spdlog::spdlog Threads::Threads)
