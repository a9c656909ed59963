# Integration tests: real rotorguard processes over Fast DDS. Each test uses its
# own DDS domain so that ctest can run them in parallel.
add_library(rotorguard_test_support INTERFACE)
target_include_directories(rotorguard_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(rotorguard_test_support INTERFACE
  ROTORGUARD_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  ROTORGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

find_package(nlohmann_json 3 REQUIRED)
rotorguard_gtest(flight_integration_test
  SOURCES integration/flight_test.cpp
  LIBS rotorguard_test_support nlohmann_json::nlohmann_json)
add_dependencies(flight_integration_test rotorguard-plant rotorguard-controller rotorguard-echo)
# Each flight starts four processes; on a 2-core CI machine two flights at once
# starve each other's lockstep (and slow readers make the plant wait), so they
# run one at a time.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/serial_flights.cmake)

rotorguard_gtest(bad_input_test
  SOURCES integration/bad_input_test.cpp
  LIBS rotorguard_test_support)
add_dependencies(bad_input_test rotorguard-plant rotorguard-controller rotorguard-launch)

rotorguard_gtest(step_response_test
  SOURCES step_response_test.cpp
  LIBS rotorguard_plant_core rotorguard_control)
