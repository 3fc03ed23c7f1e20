tactile_add_test(launch_unit_test SOURCES launch_test.cpp LIBS tactile::launch LABELS unit TIMEOUT 60)
