tactile_add_test(predictor_forecast_unit LABELS unit TIMEOUT 60
  SOURCES forecast_test.cpp
  LIBS tactile::forecast)
