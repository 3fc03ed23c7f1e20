if(TARGET tactile::displacement_service AND TARGET tactile::sim)
  tactile_add_test(displacement_service_dds SOURCES service_test.cpp
                   LIBS tactile::displacement_service tactile::sim DDS LABELS integration TIMEOUT 120)
endif()
