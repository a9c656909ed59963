# rotorguard-train: the CNN trained on a recording's IMU windows.
add_library(rotorguard_train_core STATIC train_config.cpp cli.cpp models.cpp run.cpp)
rotorguard_target(rotorguard_train_core)
target_include_directories(rotorguard_train_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_train_core PUBLIC rotorguard_cnn rotorguard_dataset rotorguard_model rotorguard_config
                      rotorguard_export_core rotorguard_util CLI11::CLI11 spdlog::spdlog)

add_executable(rotorguard-train main.cpp)
rotorguard_target(rotorguard-train)
target_link_libraries(rotorguard-train PRIVATE rotorguard_train_core rotorguard_util)
