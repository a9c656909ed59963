add_executable(rotorguard-bench-sim sim_bench.cpp)
rotorguard_target(rotorguard-bench-sim)
target_include_directories(rotorguard-bench-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorguard-bench-sim PRIVATE rotorguard_plant_core rotorguard_control benchmark::benchmark)

add_executable(rotorguard-bench-lockstep lockstep_bench.cpp)
rotorguard_target(rotorguard-bench-lockstep)
target_include_directories(rotorguard-bench-lockstep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorguard-bench-lockstep PRIVATE rotorguard_process rotorguard_plant_core rotorguard_control rotorguard_util)
add_dependencies(rotorguard-bench-lockstep rotorguard-plant rotorguard-controller)

add_executable(rotorguard-bench-stream stream_bench.cpp)
rotorguard_target(rotorguard-bench-stream)
target_link_libraries(rotorguard-bench-stream PRIVATE rotorguard_model rotorguard_cnn rotorguard_config)

add_executable(rotorguard-bench-live live_bench.cpp)
rotorguard_target(rotorguard-bench-live)
target_link_libraries(rotorguard-bench-live PRIVATE rotorguard_process rotorguard_dds rotorguard_util CLI11::CLI11)
add_dependencies(rotorguard-bench-live rotorguard-inference)

# PX4 sensor_combined -> rotorguard-inference --source px4 -> detection read,
# against the plain DDS delivery of the same samples, in one run.
add_executable(rotorguard-bench-px4-latency px4_latency_bench.cpp)
rotorguard_target(rotorguard-bench-px4-latency)
target_include_directories(rotorguard-bench-px4-latency PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorguard-bench-px4-latency PRIVATE rotorguard_process rotorguard_dds_foreign rotorguard_model
                      rotorguard_util CLI11::CLI11)
add_dependencies(rotorguard-bench-px4-latency rotorguard-inference)

# Bytes per flight-second of recordings and the trainer's load rate.
add_executable(rotorguard-bench-recording recording_bench.cpp)
rotorguard_target(rotorguard-bench-recording)
target_link_libraries(rotorguard-bench-recording PRIVATE rotorguard_dataset rotorguard_recording CLI11::CLI11)
