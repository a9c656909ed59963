# The controller's core (config, missions, PID, gain schedule; no DDS) and its
# DDS adapter.
add_library(rotorguard_controller_core STATIC controller_config.cpp controller_core.cpp)
rotorguard_target(rotorguard_controller_core)
target_include_directories(rotorguard_controller_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(rotorguard_controller_core PUBLIC rotorguard_control rotorguard_dynamics rotorguard_config rotorguard_util
  rotorguard_vehicle_set)

add_library(rotorguard_controller_node STATIC controller_node.cpp)
rotorguard_target(rotorguard_controller_node)
target_link_libraries(rotorguard_controller_node PUBLIC rotorguard_controller_core rotorguard_dds_convert spdlog::spdlog)

add_executable(rotorguard-controller main.cpp)
rotorguard_target(rotorguard-controller)
target_link_libraries(rotorguard-controller PRIVATE rotorguard_controller_node rotorguard_util)

rotorguard_gtest(controller_alarm_board_test SOURCES tests/alarm_board_test.cpp LIBS rotorguard_controller_core rotorguard_test_support)
rotorguard_gtest(controller_core_test SOURCES tests/controller_core_test.cpp LIBS rotorguard_controller_core rotorguard_test_support)

# The reaction flown on the real plant core, in process (no DDS).
rotorguard_gtest(controller_reaction_flight_test SOURCES tests/fault_reaction_flight_test.cpp
  LIBS rotorguard_controller_core rotorguard_plant_core rotorguard_test_support)
