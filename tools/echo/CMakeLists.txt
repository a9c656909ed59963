add_executable(rotorguard-echo main.cpp)
rotorguard_target(rotorguard-echo)
target_link_libraries(rotorguard-echo PRIVATE rotorguard_dds rotorguard_util nlohmann_json::nlohmann_json)
