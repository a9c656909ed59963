# rotorguard-launch: runs the services of one run together (launcher.hpp).
add_library(rotorguard_launch_core STATIC launch_config.cpp launcher.cpp)
rotorguard_target(rotorguard_launch_core)
target_include_directories(rotorguard_launch_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_launch_core PUBLIC rotorguard_config rotorguard_util rotorguard_process)

add_executable(rotorguard-launch main.cpp)
rotorguard_target(rotorguard-launch)
target_link_libraries(rotorguard-launch PRIVATE rotorguard_launch_core)

# The tests run the real binary with small shell scripts as services.
rotorguard_gtest(launch_test SOURCES tests/launch_test.cpp tests/launch_config_test.cpp
                 LIBS rotorguard_launch_core)
if(TARGET launch_test)
  target_compile_definitions(launch_test PRIVATE LAUNCH_BIN="$<TARGET_FILE:rotorguard-launch>"
                             ROTORGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(launch_test rotorguard-launch)
endif()
