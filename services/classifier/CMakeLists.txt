# The inference stage, part 1: tactile::inference (the event window, resampling by stamps, cadence, worker,
# health; pure, no DDS; also used by services/predictor), tactile::classifier_service (the DDS plumbing shared
# with the predictor, and the classifier service) and the tactile-classifier program. See docs/inference.md.
tactile_library(inference
  SOURCES src/window.cpp src/classify.cpp src/health.cpp
  PUBLIC_DEPS tactile::core tactile::nn Threads::Threads)

tactile_library(classifier_service
  SOURCES src/sensor_pipeline.cpp src/adapter.cpp src/classifier.cpp
  PUBLIC_DEPS tactile::inference tactile::dds)

tactile_executable(tactile-classifier SOURCES main.cpp DEPS tactile::classifier_service tactile::cli)
