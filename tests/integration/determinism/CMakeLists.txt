# Determinism (issue 6 item 6): simulated camera images recorded once into an MCAP and replayed twice into a
# fresh tactile-displacement (and tactile-classifier, with models/lstm.tnn) give byte-identical
# DisplacementFields (and ContactEvents), matched by header.stamp. Real processes on DDS (own domain, private
# network namespace); the recordings are compared by determinism-compare (tactile::mcap + tactile::typesys).
add_executable(determinism-compare compare.cpp)
target_link_libraries(determinism-compare PRIVATE tactile::mcap tactile::typesys)
tactile_target_warnings(determinism-compare)
tactile_add_test(determinism_replay DDS LABELS integration TIMEOUT 150
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_BINARY_DIR}/bin $<TARGET_FILE:determinism-compare>
          ${PROJECT_SOURCE_DIR})
