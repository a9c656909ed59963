# rotorguard-ros2-msgs: idl/*.idl as the ROS 2 message package rotorguard_msgs
# (idl_to_msg.hpp), for services started with --ros2-names also|only.
add_library(rotorguard_ros2_msgs_core STATIC idl_to_msg.cpp)
rotorguard_target(rotorguard_ros2_msgs_core)
target_include_directories(rotorguard_ros2_msgs_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)

add_executable(rotorguard-ros2-msgs main.cpp)
rotorguard_target(rotorguard-ros2-msgs)
target_link_libraries(rotorguard-ros2-msgs PRIVATE rotorguard_ros2_msgs_core rotorguard_util)

# The package at build time, into build/ros2/rotorguard_msgs, from every
# top-level idl file: the tool lists idl/ itself, and the glob (checked again
# at each build) reruns it when a file is added.
file(GLOB_RECURSE ROTORGUARD_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/*.idl)
set(ROTORGUARD_MSGS_BUILD_DIR ${CMAKE_BINARY_DIR}/ros2/rotorguard_msgs)
add_custom_command(
  OUTPUT ${ROTORGUARD_MSGS_BUILD_DIR}.stamp
  COMMAND rotorguard-ros2-msgs --idl ${CMAKE_SOURCE_DIR}/idl --version ${PROJECT_VERSION}
          --out ${ROTORGUARD_MSGS_BUILD_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${ROTORGUARD_MSGS_BUILD_DIR}.stamp
  DEPENDS rotorguard-ros2-msgs ${ROTORGUARD_IDL_FILES}
  COMMENT "rotorguard_msgs from idl/*.idl"
  VERBATIM)
add_custom_target(rotorguard_msgs ALL DEPENDS ${ROTORGUARD_MSGS_BUILD_DIR}.stamp)
# The committed copy (ros2/rotorguard_msgs, what a ROS 2 workspace takes) made
# again from the IDL; ros2_msgs_test fails while it is stale.
add_custom_target(rotorguard_msgs_update
  COMMAND rotorguard-ros2-msgs --idl ${CMAKE_SOURCE_DIR}/idl --version ${PROJECT_VERSION}
          --out ${CMAKE_SOURCE_DIR}/ros2/rotorguard_msgs
  DEPENDS rotorguard-ros2-msgs
  COMMENT "ros2/rotorguard_msgs from idl/*.idl"
  VERBATIM)

rotorguard_gtest(ros2_msgs_test SOURCES tests/idl_to_msg_test.cpp LIBS rotorguard_ros2_msgs_core)
if(TARGET ros2_msgs_test)
  target_compile_definitions(ros2_msgs_test PRIVATE ROTORGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             ROTORGUARD_VERSION="${PROJECT_VERSION}")
endif()
