cmake_minimum_required(VERSION 3.22)
project(tactile VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Contact-event detection and prediction on vision-based tactile sensors, as DDS services")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TactileOptions)      # every option with its default, in one place
include(TactileWarnings)     # tactile_target_warnings()
include(TactileIdl)          # tactile_idl_generate()
include(TactileTesting)      # tactile_add_test()
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Every executable lands in one folder so the `tactile` dispatcher finds its verbs beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(TactileDependencies)  # the packages the libraries link (also read by the installed tactileConfig.cmake)
if(TACTILE_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    message(WARNING "libtorch not found: training tools are not built (apt-get install libtorch-dev)")
    set(TACTILE_WITH_TORCH OFF)
  endif()
endif()

add_subdirectory(idl)

# Libraries under common/, services/, tools/: each folder that exists is built.
foreach(area common services tools)
  file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*)
  list(SORT _dirs)
  foreach(_d ${_dirs})
    if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
      add_subdirectory(${_d})
    endif()
  endforeach()
endforeach()

# find_package(tactile) for code built against the libraries (docs/install.md): the exported targets
# tactile::<name>, the dependencies found again by the config file.
include(CMakePackageConfigHelpers)
set(TACTILE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tactile)
install(EXPORT tactileTargets NAMESPACE tactile:: DESTINATION ${TACTILE_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(cmake/tactileConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/tactileConfig.cmake
  INSTALL_DESTINATION ${TACTILE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tactileConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tactileConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tactileConfigVersion.cmake
  cmake/TactileDependencies.cmake DESTINATION ${TACTILE_CMAKE_DIR} COMPONENT dev)

if(TACTILE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
