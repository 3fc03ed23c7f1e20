# The IDL files are the contract between processes and the only committed form of the messages.
# Code for both vendors is generated here, into the build tree.
set(TACTILE_IDL_FILES
  builtin_interfaces/msg/Time.idl
  std_msgs/msg/Header.idl
  sensor_msgs/msg/Image.idl
  sensor_msgs/msg/CompressedImage.idl
  tactile_msgs/msg/Counter.idl
  tactile_msgs/msg/DisplacementField.idl
  tactile_msgs/msg/ContactEvent.idl
  tactile_msgs/msg/PredictedFields.idl
  tactile_msgs/msg/ContactForecast.idl
  tactile_msgs/msg/GripperCommand.idl
  tactile_msgs/msg/GripperState.idl
  tactile_msgs/msg/ContactState.idl
  tactile_msgs/msg/Diagnostics.idl
  tactile_msgs/msg/Command.idl)
set(TACTILE_IDL_FILES ${TACTILE_IDL_FILES} PARENT_SCOPE)

# tactile::msgs_fastdds - C++ types and PubSubTypes (fastddsgen -typeros2), for the services.
tactile_idl_generate(tactile_msgs_fastdds VENDOR fastdds ROOT ${CMAKE_CURRENT_SOURCE_DIR} FILES ${TACTILE_IDL_FILES})
add_library(tactile::msgs_fastdds ALIAS tactile_msgs_fastdds)
# tactile::msgs_cyclone - C types and topic descriptors (idlc), for the tools and interop tests.
tactile_idl_generate(tactile_msgs_cyclone VENDOR cyclone ROOT ${CMAKE_CURRENT_SOURCE_DIR} FILES ${TACTILE_IDL_FILES})
add_library(tactile::msgs_cyclone ALIAS tactile_msgs_cyclone)
# tactile::idl_text - the IDL texts themselves, for dynamic decoding (echo) and recording schemas.
tactile_idl_embed(tactile_idl_text ROOT ${CMAKE_CURRENT_SOURCE_DIR} FILES ${TACTILE_IDL_FILES})
add_library(tactile::idl_text ALIAS tactile_idl_text)
