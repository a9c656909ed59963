# rotorguard-echo: one topic's samples as JSON lines (sample_json.hpp), or counts.
add_library(rotorguard_echo_json STATIC sample_json.cpp)
rotorguard_target(rotorguard_echo_json)
target_include_directories(rotorguard_echo_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorguard_echo_json PUBLIC rotorguard_dds nlohmann_json::nlohmann_json)

add_executable(rotorguard-echo main.cpp)
rotorguard_target(rotorguard-echo)
target_link_libraries(rotorguard-echo PRIVATE rotorguard_echo_json rotorguard_util)

rotorguard_gtest(echo_json_test SOURCES tests/sample_json_test.cpp LIBS rotorguard_echo_json)
