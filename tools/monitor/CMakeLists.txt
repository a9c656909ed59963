# rotorguard-monitor: the bookkeeping and its text without DDS (monitor_core,
# unit-tested), the subscriptions (monitor_node), and a main that wires them.
add_library(rotorguard_monitor_core STATIC monitor.cpp render.cpp)
rotorguard_target(rotorguard_monitor_core)
target_include_directories(rotorguard_monitor_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_monitor_core PUBLIC rotorguard_dynamics nlohmann_json::nlohmann_json)

add_executable(rotorguard-monitor main.cpp monitor_node.cpp)
rotorguard_target(rotorguard-monitor)
target_link_libraries(rotorguard-monitor PRIVATE rotorguard_monitor_core rotorguard_dds rotorguard_util)

rotorguard_gtest(monitor_test
  SOURCES tests/monitor_test.cpp
  LIBS rotorguard_monitor_core)
