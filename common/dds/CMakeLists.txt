# tactile::dds - the Fast DDS layer every service stands on: participant, typed publishers and subscribers
# with RAII, QoS presets, ROS 2 naming, message validation, conversions to plain types, Diagnostics.
tactile_library(dds
  SOURCES src/naming.cpp src/qos.cpp src/participant.cpp src/validate.cpp src/convert.cpp src/diagnostics.cpp src/generic.cpp
  PUBLIC_DEPS tactile::core tactile::msgs_fastdds fastrtps fastcdr opencv_core)
