# rotorguard-campaign: flies a campaign spec with the real services into one recording.
add_library(rotorguard_campaign_core STATIC campaign_files.cpp runner.cpp)
rotorguard_target(rotorguard_campaign_core)
target_include_directories(rotorguard_campaign_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_campaign_core PUBLIC rotorguard_scenario rotorguard_process
  rotorguard_dds rotorguard_util rotorguard_model SQLiteCpp yaml-cpp)

add_executable(rotorguard-campaign main.cpp)
rotorguard_target(rotorguard-campaign)
target_link_libraries(rotorguard-campaign PRIVATE rotorguard_campaign_core rotorguard_recording)
# The campaign starts these.
add_dependencies(rotorguard-campaign rotorguard-plant rotorguard-controller rotorguard-fault-injector rotorguard-recorder)
