# tactile-train: trains the paper's classifiers and predictors with libtorch (CPU) and exports them to the
# tactile::nn model format. Only this tool, tactile-eval's torch-free parts and the parity tests see torch.
if(NOT TACTILE_WITH_TORCH)
  return()
endif()
# libtorch's headers are C++17-clean and compile as C++20 here (checked with Debian's 1.13.1).
add_library(tactile_train_nets STATIC src/nets.cpp)
add_library(tactile::train_nets ALIAS tactile_train_nets)
target_include_directories(tactile_train_nets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tactile_train_nets PUBLIC tactile::nn tactile::core ${TORCH_LIBRARIES})
tactile_target_warnings(tactile_train_nets)

add_library(tactile_train STATIC src/trainer.cpp)
add_library(tactile::train ALIAS tactile_train)
target_link_libraries(tactile_train PUBLIC tactile::train_nets tactile::dataset PRIVATE nlohmann_json::nlohmann_json)
tactile_target_warnings(tactile_train)

tactile_executable(tactile-train SOURCES main.cpp DEPS tactile::train CLI11::CLI11)
