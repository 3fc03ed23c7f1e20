tactile_add_test(tracking_interpolate_test SOURCES test_interpolate.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
tactile_add_test(tracking_visualize_test SOURCES test_visualize.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
