# tactile_target_warnings(<target>): the project's warning set, applied per target (never to generated code).
function(tactile_target_warnings target)
  target_compile_options(${target} PRIVATE
    # Designated initializers leave defaulted members out on purpose; GCC 12 would warn for each.
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor -Wno-missing-field-initializers>
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra>)
  if(TACTILE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# tactile_library(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Builds tactile_<name> with alias tactile::<name>; public headers in include/ beside the CMakeLists.
function(tactile_library name)
  cmake_parse_arguments(A "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tactile_${name} ${A_SOURCES})
  add_library(tactile::${name} ALIAS tactile_${name})
  target_include_directories(tactile_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(tactile_${name} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  tactile_target_warnings(tactile_${name})
  # Installed as tactile::<name> for find_package(tactile) (docs/install.md).
  set_target_properties(tactile_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS tactile_${name} EXPORT tactileTargets COMPONENT dev)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev OPTIONAL)
endfunction()

# tactile_executable(<name> SOURCES ... [DEPS ...]): a program installed to bin/.
function(tactile_executable name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
  tactile_target_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endfunction()
