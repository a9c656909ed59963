# rotorguard-eval's library: metrics of window predictions (metrics.hpp), metrics.json
# and the HTML/SVG report (report.hpp). Label helpers in labels.hpp.
add_library(rotorguard_evaluate_core STATIC metrics.cpp report.cpp rotors.cpp survival.cpp svg.cpp)
rotorguard_target(rotorguard_evaluate_core)
target_include_directories(rotorguard_evaluate_core PUBLIC ${CMAKE_SOURCE_DIR}/tools ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_evaluate_core PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog)

# Unit tests on hand-made predictions: every figure against one computed by hand.
rotorguard_gtest(evaluate_test
  SOURCES tests/metrics_test.cpp tests/latency_test.cpp tests/report_test.cpp tests/rotors_test.cpp
          tests/survival_test.cpp
  LIBS rotorguard_evaluate_core rotorguard_dynamics rotorguard_test_support
       nlohmann_json::nlohmann_json)

# The command line and the run (classification on the worker pool, scores, report).
add_library(rotorguard_evaluate_run STATIC cli.cpp classify.cpp run.cpp scores.cpp survival_read.cpp)
rotorguard_target(rotorguard_evaluate_run)
target_link_libraries(rotorguard_evaluate_run PUBLIC rotorguard_evaluate_core rotorguard_dataset rotorguard_model
                      rotorguard_cnn rotorguard_util rotorguard_export_core rotorguard_recording SQLiteCpp CLI11::CLI11
                      spdlog::spdlog yaml-cpp)

add_executable(rotorguard-eval main.cpp)
rotorguard_target(rotorguard-eval)
target_link_libraries(rotorguard-eval PRIVATE rotorguard_evaluate_run rotorguard_config)
