# tactile-eval on a small ground-truth dataset with the shipped models, and tactile-sim describe on one of the
# windows it lists as misclassified.
if(TARGET tactile-eval)
  tactile_add_test(eval_report_tools LABELS integration TIMEOUT 240
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}/models)
endif()
