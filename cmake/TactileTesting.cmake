# tactile_add_test(<name> SOURCES ... [LIBS ...] LABELS <unit|integration|interop|system|...>
#                  [TIMEOUT seconds] [DDS|OWN_NETWORK] [ARGS ...] [COMMAND ...])
# Builds a GoogleTest program (or runs COMMAND instead) and registers it with ctest, with its labels and a
# TIMEOUT (default 120 s). OWN_NETWORK tests get a domain id and make their own network namespaces or
# containers (tests/tools/multihost, tests/tools/containers). DDS tests get a domain id of their own (ROS_DOMAIN_ID, 100 + n) and run inside a
# private network namespace holding only a loopback interface (tests/tools/isolated), so no test ever sends
# traffic beyond this machine or sees another test's.
set(_TACTILE_TEST_DIR ${CMAKE_CURRENT_LIST_DIR}/../tests)
set_property(GLOBAL PROPERTY TACTILE_NEXT_DOMAIN 100)

function(tactile_next_domain out)
  get_property(d GLOBAL PROPERTY TACTILE_NEXT_DOMAIN)
  math(EXPR n "${d} + 1")
  if(n GREATER 230)
    message(FATAL_ERROR "tactile_add_test: out of DDS domain ids for tests")
  endif()
  set_property(GLOBAL PROPERTY TACTILE_NEXT_DOMAIN ${n})
  set(${out} ${d} PARENT_SCOPE)
endfunction()

function(tactile_add_test name)
  cmake_parse_arguments(A "DDS;OWN_NETWORK" "TIMEOUT" "SOURCES;LIBS;LABELS;ARGS;COMMAND;ENVIRONMENT" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  if(A_SOURCES)
    add_executable(${name} ${A_SOURCES})
    target_link_libraries(${name} PRIVATE ${A_LIBS} tactile_test_scratch GTest::gtest GTest::gtest_main Threads::Threads)
    tactile_target_warnings(${name})
    set(cmd $<TARGET_FILE:${name}> ${A_ARGS})
  else()
    set(cmd ${A_COMMAND} ${A_ARGS})
  endif()
  set(env "TACTILE_BIN_DIR=${CMAKE_BINARY_DIR}/bin" "TACTILE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
          "TACTILE_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp/${name}" ${A_ENVIRONMENT})
  if(A_DDS OR A_OWN_NETWORK)
    tactile_next_domain(domain)
    list(APPEND env "ROS_DOMAIN_ID=${domain}")
  endif()
  if(A_DDS)
    set(cmd ${PROJECT_SOURCE_DIR}/tests/tools/isolated ${name} ${cmd})
  endif()
  add_test(NAME ${name} COMMAND ${cmd})
  set_tests_properties(${name} PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT} ENVIRONMENT "${env}")
endfunction()
