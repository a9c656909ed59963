# The core (what is published, in which order) without DDS; the node is its
# DDS adapter.
add_library(rotorguard_fault_injector_core STATIC publication.cpp)
rotorguard_target(rotorguard_fault_injector_core)
target_include_directories(rotorguard_fault_injector_core PUBLIC ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(rotorguard_fault_injector_core PUBLIC rotorguard_scenario fmt::fmt)

add_library(rotorguard_fault_injector_node STATIC injector_node.cpp)
rotorguard_target(rotorguard_fault_injector_node)
target_link_libraries(rotorguard_fault_injector_node PUBLIC rotorguard_fault_injector_core rotorguard_dds_convert
                      spdlog::spdlog)

add_executable(rotorguard-fault-injector main.cpp)
rotorguard_target(rotorguard-fault-injector)
target_link_libraries(rotorguard-fault-injector PRIVATE rotorguard_fault_injector_node rotorguard_util)

rotorguard_gtest(fault_injector_publication_test SOURCES tests/publication_test.cpp
  LIBS rotorguard_fault_injector_core)
