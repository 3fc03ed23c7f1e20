# tactile_test_support: deterministic fixture values for every message type, and value diffs.
add_library(tactile_test_support STATIC fixtures.cpp)
target_include_directories(tactile_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tactile_test_support PUBLIC tactile::typesys)
tactile_target_warnings(tactile_test_support)
