# rotorguard_control: the cascaded flight controller (paper section 3.2 gains),
# quad-X mixer and mission planner. Pure C++, no DDS: services/controller wraps it.
add_library(rotorguard_control STATIC
  attitude_control.cpp
  cascade.cpp
  effectiveness.cpp
  gains.cpp
  mission.cpp
  mixer.cpp
  position_control.cpp
  rate_control.cpp
  reaction.cpp)
rotorguard_target(rotorguard_control)
target_include_directories(rotorguard_control PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_control PUBLIC rotorguard_config Eigen3::Eigen)

rotorguard_gtest(control_test
  SOURCES
    tests/attitude_control_test.cpp
    tests/closed_loop_test.cpp
    tests/effectiveness_test.cpp
    tests/gains_test.cpp
    tests/mission_test.cpp
    tests/mixer_test.cpp
    tests/rate_control_test.cpp
    tests/reaction_test.cpp
  LIBS rotorguard_control)
if(TARGET control_test)
  # The shipped gain files, found from any working directory.
  target_compile_definitions(control_test PRIVATE
    ROTORGUARD_CONFIG_DIR="${ROTORGUARD_SOURCE_CONFIG_DIR}")
endif()
