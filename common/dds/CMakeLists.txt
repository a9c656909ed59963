# Vehicle sets (vehicle_set.hpp) on their own, without Fast DDS: the
# controller's core reads one from its file.
add_library(rotorguard_vehicle_set STATIC vehicle_set.cpp)
rotorguard_target(rotorguard_vehicle_set)
target_include_directories(rotorguard_vehicle_set PUBLIC ${CMAKE_SOURCE_DIR}/common)

add_library(rotorguard_dds STATIC participant.cpp vehicle_filter.cpp)
rotorguard_target(rotorguard_dds)
target_include_directories(rotorguard_dds PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_dds PUBLIC rotorguard_vehicle_set rotorguard_idl rotorguard_util fastrtps fastcdr)

rotorguard_gtest(dds_vehicle_set_test SOURCES tests/vehicle_set_test.cpp LIBS rotorguard_dds)

# ROS 2 names of the topics (--ros2-names): ros2_names.hpp.
target_sources(rotorguard_dds PRIVATE ros2_names.cpp)
rotorguard_gtest(dds_ros2_names_test SOURCES tests/ros2_names_test.cpp LIBS rotorguard_dds)

# The IDL samples to and from the physics' plain structs (convert.hpp).
add_library(rotorguard_dds_convert STATIC convert.cpp)
rotorguard_target(rotorguard_dds_convert)
target_link_libraries(rotorguard_dds_convert PUBLIC rotorguard_dds rotorguard_dynamics)
rotorguard_gtest(dds_convert_test SOURCES tests/convert_test.cpp LIBS rotorguard_dds_convert)

# The foreign sample types (PX4's, AP_DDS's) bound to the participant
# templates (foreign_types.hpp): the inference service, the replay tool, the
# benches and the fuzzers read and write them.
add_library(rotorguard_dds_foreign INTERFACE)
target_link_libraries(rotorguard_dds_foreign INTERFACE rotorguard_dds rotorguard_foreign_idl)
