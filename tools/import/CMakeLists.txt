# rotorguard-import: flight logs rotorguard did not write (PX4 ULog, ArduPilot
# DataFlash, CSV) as flights of a recording (import.hpp).
add_library(rotorguard_import_core STATIC import.cpp)
rotorguard_target(rotorguard_import_core)
target_include_directories(rotorguard_import_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_import_core PUBLIC rotorguard_logs rotorguard_recording rotorguard_config)

add_executable(rotorguard-import main.cpp)
rotorguard_target(rotorguard-import)
target_link_libraries(rotorguard-import PRIVATE rotorguard_import_core rotorguard_util)

rotorguard_gtest(import_test SOURCES tests/import_test.cpp LIBS rotorguard_import_core rotorguard_dataset rotorguard_test_support)
if(TARGET import_test)
  add_dependencies(import_test rotorguard-import rotorguard-export)
endif()
