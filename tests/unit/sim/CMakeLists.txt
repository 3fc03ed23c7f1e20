tactile_add_test(sim_model_test SOURCES model_test.cpp LIBS tactile::sim LABELS unit TIMEOUT 60)
tactile_add_test(sim_physics_test SOURCES physics_test.cpp LIBS tactile::sim LABELS unit TIMEOUT 120)
tactile_add_test(sim_render_test SOURCES render_test.cpp LIBS tactile::sim opencv_imgproc LABELS unit TIMEOUT 120)
