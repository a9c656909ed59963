# The core (the engine and the foreign streams' rules) without DDS; the node
# is its DDS adapter.
add_library(rotorguard_inference_core STATIC engine.cpp foreign.cpp)
rotorguard_target(rotorguard_inference_core)
target_include_directories(rotorguard_inference_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(rotorguard_inference_core PUBLIC rotorguard_cnn rotorguard_model rotorguard_dataset
                      Boost::headers Threads::Threads)

add_library(rotorguard_inference_node STATIC inference_node.cpp)
rotorguard_target(rotorguard_inference_node)
target_link_libraries(rotorguard_inference_node PUBLIC rotorguard_inference_core rotorguard_dds rotorguard_util
                      rotorguard_dds_foreign)

add_executable(rotorguard-inference main.cpp cli.cpp)
rotorguard_target(rotorguard-inference)
target_link_libraries(rotorguard-inference PRIVATE rotorguard_inference_node rotorguard_util)

rotorguard_gtest(inference_engine_test
  SOURCES tests/engine_test.cpp tests/foreign_test.cpp
  LIBS rotorguard_inference_core rotorguard_test_support)

rotorguard_gtest(inference_node_options_test
  SOURCES tests/node_options_test.cpp
  LIBS rotorguard_inference_node)

# No DDS, no model: the ring alone, so that a ThreadSanitizer build
# (deploy/test.sh, -DROTORGUARD_SANITIZE=thread) needs only this target.
rotorguard_gtest(inference_ring_test
  SOURCES tests/ring_test.cpp
  LIBS Boost::headers Threads::Threads)
target_include_directories(inference_ring_test PRIVATE ${CMAKE_SOURCE_DIR}/services)
