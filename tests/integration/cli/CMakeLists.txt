# Every program's command line behaves the same: --help prints and exits 0, an unknown option exits 2 with
# a message. (DDS: a program that wrongly starts anyway stays inside a private network namespace.)
tactile_add_test(cli_programs DDS LABELS integration TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/programs.sh ${CMAKE_BINARY_DIR}/bin)
