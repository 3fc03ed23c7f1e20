# Integration tests of the inference services: real processes on DDS (own domain, private network namespace).
# Models are random-weight test models made with the tactile::nn API (inference-make-test-models): these
# tests check plumbing, windowing, gaps, rates and determinism, not accuracy.
add_executable(inference-field-pub field_pub.cpp)
target_link_libraries(inference-field-pub PRIVATE tactile::dds tactile::dataset tactile::nn tactile::cli)
tactile_target_warnings(inference-field-pub)
add_executable(inference-make-test-models make_test_models.cpp)
target_link_libraries(inference-make-test-models PRIVATE tactile::nn tactile::cli)
tactile_target_warnings(inference-make-test-models)

set(_inf_args ${CMAKE_BINARY_DIR}/bin $<TARGET_FILE_DIR:inference-field-pub> ${CMAKE_CURRENT_SOURCE_DIR})
foreach(_case classifier_events classifier_faults classifier_determinism predictor_forecast service_errors)
  tactile_add_test(inference_${_case} DDS LABELS integration TIMEOUT 90
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${_case} ${_inf_args})
endforeach()
