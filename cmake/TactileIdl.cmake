# Code generation from the IDL files in idl/, into the build tree. Nothing generated is committed.
#
# tactile_idl_generate(<target> VENDOR fastdds|cyclone ROOT <idl root> FILES <paths relative to ROOT>... [INSTALL])
#   Creates the static library <target> holding the generated code, with its include directory; INSTALL also
#   installs the generated headers (under include/tactile_idl/<vendor>).
#   fastdds: fastddsgen -typeros2 (wire type names pkg::msg::dds_::T_), C++ classes + PubSubTypes.
#   cyclone: idlc -x final -t (C structs + dds_topic_descriptor_t; the ROS 2 type name is set at run time,
#            see tactile/rawdds).
# tactile_idl_embed(<target> ROOT <idl root> FILES ...)
#   Creates a library exposing the IDL texts: tactile::idl::embedded_files().
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
find_program(IDLC_EXECUTABLE idlc HINTS ${CycloneDDS_DIR}/../../../bin REQUIRED)
set(_TACTILE_IDL_SCRIPT_DIR ${CMAKE_CURRENT_LIST_DIR})

function(tactile_idl_generate target)
  cmake_parse_arguments(A "INSTALL" "VENDOR;ROOT" "FILES" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${A_VENDOR})
  set(all_idl)
  foreach(f ${A_FILES})
    list(APPEND all_idl ${A_ROOT}/${f})
  endforeach()
  set(sources)
  foreach(f ${A_FILES})
    get_filename_component(dir ${f} DIRECTORY)
    get_filename_component(name ${f} NAME_WE)
    if(A_VENDOR STREQUAL "fastdds")
      set(outs ${out}/${dir}/${name}.cxx ${out}/${dir}/${name}.h
               ${out}/${dir}/${name}PubSubTypes.cxx ${out}/${dir}/${name}PubSubTypes.h)
      add_custom_command(OUTPUT ${outs}
        COMMAND ${CMAKE_COMMAND} -DGEN=${FASTDDSGEN_EXECUTABLE} -DROOT=${A_ROOT} -DFILE=${f} -DOUT=${out}
                -P ${_TACTILE_IDL_SCRIPT_DIR}/TactileFastddsgen.cmake
        DEPENDS ${all_idl} ${_TACTILE_IDL_SCRIPT_DIR}/TactileFastddsgen.cmake
        COMMENT "fastddsgen ${f}" VERBATIM)
      list(APPEND sources ${out}/${dir}/${name}.cxx ${out}/${dir}/${name}PubSubTypes.cxx)
    elseif(A_VENDOR STREQUAL "cyclone")
      set(outs ${out}/${dir}/${name}.c ${out}/${dir}/${name}.h)
      add_custom_command(OUTPUT ${outs}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${out}/${dir}
        COMMAND ${IDLC_EXECUTABLE} -x final -t -W no-implicit-extensibility -I ${A_ROOT} -o ${out}/${dir} ${A_ROOT}/${f}
        DEPENDS ${all_idl}
        COMMENT "idlc ${f}" VERBATIM)
      list(APPEND sources ${out}/${dir}/${name}.c)
    else()
      message(FATAL_ERROR "tactile_idl_generate: VENDOR must be fastdds or cyclone, not '${A_VENDOR}'")
    endif()
  endforeach()
  add_library(${target} STATIC ${sources})
  # Both vendors generate <pkg>/msg/<Name>.h: installed side by side under include/tactile_idl/<vendor>.
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${out}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tactile_idl/${A_VENDOR}>)
  if(A_INSTALL)
    install(DIRECTORY ${out}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tactile_idl/${A_VENDOR} COMPONENT dev
            FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp" PATTERN ".tmp" EXCLUDE)
  endif()
  # Generated code is not ours to fix: no project warnings on it.
  target_compile_options(${target} PRIVATE -w)
  if(A_VENDOR STREQUAL "fastdds")
    target_link_libraries(${target} PUBLIC fastrtps fastcdr)
  else()
    target_link_libraries(${target} PUBLIC CycloneDDS::ddsc)
  endif()
endfunction()

function(tactile_idl_embed target)
  cmake_parse_arguments(A "" "ROOT" "FILES" ${ARGN})
  set(all_idl)
  foreach(f ${A_FILES})
    list(APPEND all_idl ${A_ROOT}/${f})
  endforeach()
  set(cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_idl.cpp)
  add_custom_command(OUTPUT ${cpp}
    COMMAND ${CMAKE_COMMAND} -DROOT=${A_ROOT} "-DFILES=${A_FILES}" -DOUT=${cpp}
            -P ${_TACTILE_IDL_SCRIPT_DIR}/TactileIdlEmbed.cmake
    DEPENDS ${all_idl} ${_TACTILE_IDL_SCRIPT_DIR}/TactileIdlEmbed.cmake
    COMMENT "embedding IDL texts" VERBATIM)
  add_library(${target} STATIC ${cpp})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()
