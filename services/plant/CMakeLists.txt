# Core (no DDS): what unit tests and benchmarks drive.
add_library(rotorguard_plant_core STATIC plant.cpp inputs.cpp)
rotorguard_target(rotorguard_plant_core)
target_include_directories(rotorguard_plant_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(rotorguard_plant_core PUBLIC rotorguard_dynamics rotorguard_config fmt::fmt)

add_library(rotorguard_plant_node STATIC plant_node.cpp)
rotorguard_target(rotorguard_plant_node)
target_link_libraries(rotorguard_plant_node PUBLIC rotorguard_plant_core rotorguard_dds_convert spdlog::spdlog)

add_executable(rotorguard-plant main.cpp cli.cpp)
rotorguard_target(rotorguard-plant)
target_link_libraries(rotorguard-plant PRIVATE rotorguard_plant_node rotorguard_util)

# The plant core with autopilot IMU pipelines, flown on the cascaded controller in one process.
rotorguard_gtest(plant_test
  SOURCES tests/imu_pipeline_flight_test.cpp tests/sim_failure_test.cpp
  LIBS rotorguard_plant_core rotorguard_control)

# The plant's rules for what comes in: barrier, failsafe, scenario events.
rotorguard_gtest(plant_inputs_test SOURCES tests/inputs_test.cpp LIBS rotorguard_plant_core)
