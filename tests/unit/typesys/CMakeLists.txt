tactile_add_test(typesys_registry_test SOURCES registry_test.cpp
  LIBS tactile::typesys tactile::idl_text LABELS unit TIMEOUT 60)
tactile_add_test(typesys_cdr_test SOURCES cdr_test.cpp
  LIBS tactile::typesys LABELS unit TIMEOUT 120)
tactile_add_test(typesys_print_test SOURCES print_test.cpp
  LIBS tactile::typesys LABELS unit TIMEOUT 60)
tactile_add_test(typesys_fastdds_test SOURCES fastdds_test.cpp
  LIBS tactile::typesys tactile::msgs_fastdds LABELS unit TIMEOUT 120)
tactile_add_test(typesys_cyclone_test SOURCES cyclone_test.cpp
  LIBS tactile::typesys tactile::msgs_cyclone LABELS unit TIMEOUT 120)
