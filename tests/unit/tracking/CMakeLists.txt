tactile_add_test(tracking_interpolate_test SOURCES test_interpolate.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
tactile_add_test(tracking_visualize_test SOURCES test_visualize.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
tactile_add_test(tracking_tracker_test SOURCES test_tracker.cpp LIBS tactile::tracking LABELS unit TIMEOUT 60)
if(TARGET tactile::sim)
  tactile_add_test(tracking_sim_acceptance_test SOURCES test_sim_acceptance.cpp LIBS tactile::tracking tactile::sim
                   LABELS unit TIMEOUT 300)
endif()
