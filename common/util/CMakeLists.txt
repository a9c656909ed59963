add_library(rotorguard_util STATIC app.cpp progress.cpp)
rotorguard_target(rotorguard_util)
target_include_directories(rotorguard_util PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_util PUBLIC spdlog::spdlog CLI11::CLI11 rotorguard_config)
