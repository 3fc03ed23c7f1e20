tactile_add_test(classifier_window_unit LABELS unit TIMEOUT 60
  SOURCES window_test.cpp worker_health_test.cpp classify_test.cpp
  LIBS tactile::inference)
