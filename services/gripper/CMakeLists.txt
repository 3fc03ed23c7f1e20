# The gripper driver service: library gripper_service (driver interface, simulated driver, Robotiq 2F-85 Modbus RTU
# driver, DDS service) +
# tactile-gripper.
tactile_library(gripper_service
  SOURCES src/driver.cpp src/service.cpp src/robotiq.cpp
  PUBLIC_DEPS tactile::core tactile::dds tactile::grasp)
tactile_executable(tactile-gripper SOURCES main.cpp DEPS tactile::gripper_service tactile::cli)
