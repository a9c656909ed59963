# The classifier's policy, apart from the physics: the 21 labels and 6
# conditions, each condition's hold, the decision rule (header only).
add_library(rotorguard_labels INTERFACE)
target_include_directories(rotorguard_labels INTERFACE ${CMAKE_SOURCE_DIR}/common)
