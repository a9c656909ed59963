# rotorguard-export: a recording as CSV or ARFF, one row per IMU sample (exporter.hpp).
add_library(rotorguard_export_core STATIC exporter.cpp columns.cpp format.cpp rows.cpp ulog_export.cpp)
rotorguard_target(rotorguard_export_core)
target_include_directories(rotorguard_export_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_export_core PUBLIC rotorguard_recording rotorguard_dataset rotorguard_logs)

add_executable(rotorguard-export main.cpp)
rotorguard_target(rotorguard-export)
target_link_libraries(rotorguard-export PRIVATE rotorguard_export_core rotorguard_util)

# Unit tests on a hand-made recording, and the binary end to end. The speed test
# (export_test.ExportSpeed.*) only runs with ROTORGUARD_EXPORT_BENCH_ROWS set.
rotorguard_gtest(export_test
  SOURCES tests/export_test.cpp tests/arff_test.cpp tests/binary_test.cpp tests/speed_test.cpp
  LIBS rotorguard_export_core rotorguard_test_support)
if(TARGET export_test)
  add_dependencies(export_test rotorguard-export)
endif()
