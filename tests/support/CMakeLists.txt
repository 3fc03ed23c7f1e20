# tactile_test_support: deterministic fixture values for every message type, and value diffs.
add_library(tactile_test_support STATIC fixtures.cpp)
target_include_directories(tactile_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tactile_test_support PUBLIC tactile::typesys)
tactile_target_warnings(tactile_test_support)
# tactile_test_scratch: scratch.hpp (a fresh folder per test under $TACTILE_TEST_TMP), header-only, linked into
# every test built by tactile_add_test.
add_library(tactile_test_scratch INTERFACE)
target_include_directories(tactile_test_scratch INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
