# Test tiers, selected with ctest -L: unit (pure libraries), integration (real processes on DDS, isolated
# domain and network namespace), interop (Fast DDS <-> Cyclone DDS), system (whole pipeline), bench-smoke.
find_package(GTest REQUIRED)
add_subdirectory(support)  # test-only helpers, used by the tiers below
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*/*)
list(SORT _test_dirs)
foreach(_d ${_test_dirs})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()
