# rotorguard-replay: a recording's or a flight log's IMU on DDS again (main.cpp).
add_executable(rotorguard-replay main.cpp cli.cpp replay.cpp schedule.cpp sources.cpp)
rotorguard_target(rotorguard-replay)
target_link_libraries(rotorguard-replay PRIVATE rotorguard_import_core rotorguard_dataset rotorguard_dds_foreign rotorguard_util)
target_include_directories(rotorguard-replay PRIVATE ${CMAKE_SOURCE_DIR}/tools)
