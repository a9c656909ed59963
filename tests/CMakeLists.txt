# Integration tests: real rotorguard processes over Fast DDS. Each test uses its
# own DDS domain so that ctest can run them in parallel.
add_library(rotorguard_test_support INTERFACE)
target_include_directories(rotorguard_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(rotorguard_test_support INTERFACE
  ROTORGUARD_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  ROTORGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

rotorguard_gtest(flight_integration_test
  SOURCES integration/flight_test.cpp
  LIBS rotorguard_test_support rotorguard_dds)
add_dependencies(flight_integration_test rotorguard-plant rotorguard-controller)

rotorguard_gtest(bad_input_test
  SOURCES integration/bad_input_test.cpp
  LIBS rotorguard_test_support)
add_dependencies(bad_input_test rotorguard-plant rotorguard-controller rotorguard-launch)
