# rotorguard-train: the CNN trained on a recording's IMU windows.
add_library(rotorguard_train_core STATIC train_config.cpp)
rotorguard_target(rotorguard_train_core)
target_include_directories(rotorguard_train_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_train_core PUBLIC rotorguard_cnn rotorguard_dataset rotorguard_model rotorguard_config
                      rotorguard_export_core)

add_executable(rotorguard-train main.cpp)
rotorguard_target(rotorguard-train)
target_link_libraries(rotorguard-train PRIVATE rotorguard_train_core rotorguard_util)
