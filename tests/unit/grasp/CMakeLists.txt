tactile_add_test(grasp_world_test SOURCES world_test.cpp LIBS tactile::grasp LABELS unit TIMEOUT 60)
tactile_add_test(grasp_controller_test SOURCES controller_test.cpp LIBS tactile::grasp LABELS unit TIMEOUT 60)
tactile_add_test(grasp_experiment_test SOURCES experiment_test.cpp LIBS tactile::grasp LABELS unit TIMEOUT 60)
tactile_add_test(grasp_robotiq_test SOURCES robotiq_test.cpp LIBS tactile::gripper_service util LABELS unit TIMEOUT 60)
