# Integration tests of the inference services: real processes on DDS (own domain, private network namespace).
# Models are random-weight test models made with the tactile::nn API (inference-make-test-models): these
# tests check plumbing, windowing, gaps, rates and determinism, not accuracy.
add_executable(inference-field-pub field_pub.cpp)
target_link_libraries(inference-field-pub PRIVATE tactile::dds tactile::dataset tactile::nn tactile::cli)
tactile_target_warnings(inference-field-pub)
add_executable(inference-make-test-models make_test_models.cpp)
target_link_libraries(inference-make-test-models PRIVATE tactile::nn tactile::cli)
tactile_target_warnings(inference-make-test-models)
add_executable(inference-offline offline.cpp)
target_link_libraries(inference-offline PRIVATE tactile::nn tactile::dataset tactile::cli)
tactile_target_warnings(inference-offline)

set(_inf_args ${CMAKE_BINARY_DIR}/bin $<TARGET_FILE_DIR:inference-field-pub> ${CMAKE_CURRENT_SOURCE_DIR})
foreach(_case classifier_events classifier_faults classifier_determinism classifier_parity predictor_forecast
              service_errors)
  tactile_add_test(inference_${_case} DDS LABELS integration TIMEOUT 90
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${_case} ${_inf_args})
endforeach()
# With the shipped models (models/lstm.tnn, models/pixelmotionnet.tnn, committed by training): the default paths.
tactile_add_test(inference_shipped_models DDS LABELS integration TIMEOUT 90
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh shipped_models ${_inf_args})
set_tests_properties(inference_shipped_models PROPERTIES SKIP_RETURN_CODE 77)
