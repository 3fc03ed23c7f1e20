# The inference stage, part 2: tactile::forecast (the paper's cascade: predictor rollout + classification of
# the windows ending in the predicted fields; pure, no DDS), tactile::predictor_service and tactile-predictor.
# The event window and the DDS plumbing come from services/classifier. See docs/inference.md.
tactile_library(forecast
  SOURCES src/forecast.cpp
  PUBLIC_DEPS tactile::inference)

tactile_library(predictor_service
  SOURCES src/adapter.cpp src/predictor.cpp
  PUBLIC_DEPS tactile::forecast tactile::classifier_service)

tactile_executable(tactile-predictor SOURCES main.cpp DEPS tactile::predictor_service tactile::cli)
