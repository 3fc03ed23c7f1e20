tactile_add_test(nn_model_file_test SOURCES model_file_test.cpp LIBS tactile::nn LABELS unit TIMEOUT 60)
tactile_add_test(nn_eval_metrics_test SOURCES eval_metrics_test.cpp LIBS tactile::eval_metrics LABELS unit TIMEOUT 30)
if(TACTILE_WITH_TORCH)
  tactile_add_test(nn_parity_test SOURCES parity_test.cpp
    LIBS tactile::train_nets tactile::nn tactile::dataset LABELS unit TIMEOUT 120)
  tactile_add_test(nn_train_test SOURCES train_test.cpp LIBS tactile::train tactile::nn LABELS unit TIMEOUT 180)
endif()
