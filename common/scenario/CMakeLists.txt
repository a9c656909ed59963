# Scenarios (one run's faults, gain switches and wind changes) and campaign
# specs with their seeded draw: the model the fault injector publishes and the
# campaign tool flies, without DDS.
add_library(rotorguard_scenario STATIC scenario.cpp campaign.cpp)
rotorguard_target(rotorguard_scenario)
target_include_directories(rotorguard_scenario PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_scenario PUBLIC rotorguard_dynamics rotorguard_control rotorguard_config rotorguard_util)

rotorguard_gtest(campaign_spec_test SOURCES tests/campaign_test.cpp LIBS rotorguard_scenario)
