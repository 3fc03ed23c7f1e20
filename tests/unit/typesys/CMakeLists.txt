tactile_add_test(typesys_registry_test SOURCES registry_test.cpp
  LIBS tactile::typesys tactile::idl_text LABELS unit TIMEOUT 60)
tactile_add_test(typesys_cdr_test SOURCES cdr_test.cpp
  LIBS tactile::typesys LABELS unit TIMEOUT 120)
tactile_add_test(typesys_print_test SOURCES print_test.cpp
  LIBS tactile::typesys LABELS unit TIMEOUT 60)
tactile_add_test(typesys_fastdds_test SOURCES fastdds_test.cpp
  LIBS tactile::typesys tactile::msgs_fastdds LABELS unit TIMEOUT 120)
tactile_add_test(typesys_cyclone_test SOURCES cyclone_test.cpp
  LIBS tactile::typesys tactile::msgs_cyclone LABELS unit TIMEOUT 120)
# The independent check with Foxglove's readers. Needs node and `npm ci --prefix tests/npm` (tests/npm/README.md).
find_program(TACTILE_NODE_EXECUTABLE node)
if(TACTILE_NODE_EXECUTABLE)
  tactile_add_test(typesys_foxglove_test SOURCES foxglove_test.cpp LIBS tactile::typesys LABELS unit npm TIMEOUT 120
                   ENVIRONMENT "TACTILE_NODE=${TACTILE_NODE_EXECUTABLE}")
else()
  message(WARNING "node not found: the typesys Foxglove reader check (typesys_foxglove_test) is not built")
endif()

# Test-only IDL covering every member form and alignment case of the subset, generated for both vendors.
set(_typesys_test_idl typesys_test/msg/Inner.idl typesys_test/msg/AllTypes.idl typesys_test/msg/StringArray.idl)
tactile_idl_generate(typesys_test_msgs_fastdds VENDOR fastdds ROOT ${CMAKE_CURRENT_SOURCE_DIR}/idl FILES ${_typesys_test_idl})
tactile_idl_generate(typesys_test_msgs_cyclone VENDOR cyclone ROOT ${CMAKE_CURRENT_SOURCE_DIR}/idl FILES ${_typesys_test_idl})
foreach(vendor fastdds cyclone)
  tactile_add_test(typesys_alltypes_${vendor}_test SOURCES alltypes_${vendor}_test.cpp
    LIBS tactile::typesys typesys_test_msgs_${vendor} LABELS unit TIMEOUT 120)
  target_compile_definitions(typesys_alltypes_${vendor}_test PRIVATE
    TYPESYS_TEST_IDL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/idl")
endforeach()
