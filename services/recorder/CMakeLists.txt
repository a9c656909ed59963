add_library(rotorguard_recorder_core STATIC recorder_node.cpp)
rotorguard_target(rotorguard_recorder_core)
target_include_directories(rotorguard_recorder_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(rotorguard_recorder_core PUBLIC rotorguard_recording rotorguard_dds Threads::Threads)

add_executable(rotorguard-recorder main.cpp cli.cpp)
rotorguard_target(rotorguard-recorder)
target_link_libraries(rotorguard-recorder PRIVATE rotorguard_recorder_core rotorguard_util)

# The step accounting alone (step_ledger.hpp), no DDS.
rotorguard_gtest(recorder_step_ledger_test SOURCES tests/step_ledger_test.cpp LIBS rotorguard_recorder_core)
