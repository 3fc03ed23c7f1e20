# tactile-record / tactile-replay / tactile-mcap as processes on an isolated domain (DDS: own domain id and
# network namespace). The npm reader check runs inside when node is found (needs `npm ci --prefix tests/npm`).
find_program(TACTILE_NODE_EXECUTABLE node)
set(_node_env)
if(TACTILE_NODE_EXECUTABLE)
  set(_node_env "TACTILE_NODE=${TACTILE_NODE_EXECUTABLE}")
endif()
tactile_add_test(mcap_record_replay_test DDS SOURCES record_replay_test.cpp
                 LIBS tactile::mcap tactile::rawdds tactile::typesys nlohmann_json::nlohmann_json
                 LABELS integration TIMEOUT 120 ENVIRONMENT ${_node_env})
target_include_directories(mcap_record_replay_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/mcap)
add_dependencies(mcap_record_replay_test tactile-record tactile-replay tactile-mcap)
if(TARGET tactile-camera)
  add_dependencies(mcap_record_replay_test tactile-camera)
endif()
