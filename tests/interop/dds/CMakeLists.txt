# Cross-vendor tests: for every message type, Fast DDS writer -> Cyclone reader and the reverse, in separate
# processes, every field compared with a fixture both sides compute independently.
add_executable(interop-fastdds-peer fastdds_peer.cpp)
target_link_libraries(interop-fastdds-peer PRIVATE tactile::dds tactile_test_support CLI11::CLI11)
tactile_target_warnings(interop-fastdds-peer)
add_executable(interop-cyclone-peer cyclone_peer.cpp)
target_link_libraries(interop-cyclone-peer PRIVATE tactile::rawdds tactile_test_support CLI11::CLI11)
tactile_target_warnings(interop-cyclone-peer)

foreach(f ${TACTILE_IDL_FILES})
  get_filename_component(dir ${f} DIRECTORY)
  get_filename_component(name ${f} NAME_WE)
  set(type "${dir}/${name}")
  string(REPLACE "/" "_" id "${dir}_${name}")
  tactile_add_test(interop_fastdds_to_cyclone_${name} DDS LABELS interop TIMEOUT 60
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_pair.sh $<TARGET_FILE:interop-cyclone-peer> $<TARGET_FILE:interop-fastdds-peer>
            ${type} interop/${name})
  tactile_add_test(interop_cyclone_to_fastdds_${name} DDS LABELS interop TIMEOUT 60
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_pair.sh $<TARGET_FILE:interop-fastdds-peer> $<TARGET_FILE:interop-cyclone-peer>
            ${type} interop/${name})
endforeach()
