tactile_add_test(dds_unit_test SOURCES dds_test.cpp LIBS tactile::dds tactile::rawdds tactile_test_support LABELS unit TIMEOUT 60)
