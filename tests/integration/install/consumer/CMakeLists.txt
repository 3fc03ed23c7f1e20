# A program built against an installed tactile, as a lab's own node would be (docs/install.md).
cmake_minimum_required(VERSION 3.22)
project(tactile_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(tactile 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tactile::nn tactile::dataset tactile::dds)
