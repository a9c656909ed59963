add_library(rotorguard_inference_core STATIC engine.cpp foreign.cpp inference_node.cpp)
rotorguard_target(rotorguard_inference_core)
target_include_directories(rotorguard_inference_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(rotorguard_inference_core PUBLIC rotorguard_cnn rotorguard_model rotorguard_dataset rotorguard_dds
                      rotorguard_util rotorguard_dds_foreign Boost::headers Threads::Threads)

add_executable(rotorguard-inference main.cpp cli.cpp)
rotorguard_target(rotorguard-inference)
target_link_libraries(rotorguard-inference PRIVATE rotorguard_inference_core rotorguard_util)

rotorguard_gtest(inference_engine_test
  SOURCES tests/engine_test.cpp tests/foreign_test.cpp
  LIBS rotorguard_inference_core rotorguard_test_support)

# No DDS, no model: the ring alone, so that a ThreadSanitizer build
# (deploy/test.sh, -DROTORGUARD_SANITIZE=thread) needs only this target.
rotorguard_gtest(inference_ring_test
  SOURCES tests/ring_test.cpp
  LIBS Boost::headers Threads::Threads)
target_include_directories(inference_ring_test PRIVATE ${CMAKE_SOURCE_DIR}/services)
