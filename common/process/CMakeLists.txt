# Starting and owning child processes: the launcher, the campaign, the tests
# and the benches all start theirs through this library (process.hpp).
add_library(rotorguard_process STATIC process.cpp)
rotorguard_target(rotorguard_process)
target_include_directories(rotorguard_process PUBLIC ${CMAKE_SOURCE_DIR}/common)
