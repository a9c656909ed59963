# rotorguard-fit: a vehicle file identified from a nominal flight (fit.hpp).
add_library(rotorguard_fit_core STATIC fit.cpp)
rotorguard_target(rotorguard_fit_core)
target_include_directories(rotorguard_fit_core PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(rotorguard_fit_core PUBLIC rotorguard_recording rotorguard_dynamics)

add_executable(rotorguard-fit main.cpp)
rotorguard_target(rotorguard-fit)
target_link_libraries(rotorguard-fit PRIVATE rotorguard_fit_core rotorguard_import_core rotorguard_util)

