# Unit tests of tactile::mcap, and the independent check of its files by the npm MCAP/ROS 2 readers.
tactile_add_test(mcap_writer_reader_test SOURCES writer_reader_test.cpp LIBS tactile::mcap
                 LABELS unit TIMEOUT 60)
tactile_add_test(mcap_robustness_test SOURCES robustness_test.cpp LIBS tactile::mcap
                 LABELS unit TIMEOUT 120)
tactile_add_test(mcap_crash_test SOURCES crash_test.cpp LIBS tactile::mcap
                 LABELS unit TIMEOUT 60)

# Needs node and `npm ci --prefix tests/npm` (see tests/npm/README.md); fails with that instruction otherwise.
find_program(TACTILE_NODE_EXECUTABLE node)
if(TACTILE_NODE_EXECUTABLE)
  tactile_add_test(mcap_npm_check_test SOURCES npm_check_test.cpp LIBS tactile::mcap nlohmann_json::nlohmann_json
                   LABELS unit npm TIMEOUT 120 ENVIRONMENT "TACTILE_NODE=${TACTILE_NODE_EXECUTABLE}")
else()
  message(WARNING "node not found: the MCAP npm reader check (mcap_npm_check_test) is not built")
endif()
tactile_add_test(mcap_player_test SOURCES player_test.cpp LIBS tactile::mcap LABELS unit TIMEOUT 60)
tactile_add_test(mcap_recorder_test SOURCES recorder_test.cpp LIBS tactile::recorder tactile::typesys
                 LABELS unit TIMEOUT 60)
