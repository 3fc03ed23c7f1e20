# tactile-dataset: labelled datasets from the simulator through the real displacement pipeline.
add_library(tactile_datagen STATIC generate.cpp)
target_include_directories(tactile_datagen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tactile_datagen PUBLIC tactile::sim tactile::tracking tactile::dataset Threads::Threads)
tactile_target_warnings(tactile_datagen)
tactile_executable(tactile-dataset SOURCES main.cpp DEPS tactile_datagen tactile::cli)
