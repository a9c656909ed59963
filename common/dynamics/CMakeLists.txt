add_library(rotorguard_dynamics STATIC vehicle.cpp vehicle_family.cpp quadrotor.cpp imu.cpp imu_pipeline.cpp vehicle_sim.cpp rotor_fault.cpp wind.cpp battery.cpp)
rotorguard_target(rotorguard_dynamics)
target_include_directories(rotorguard_dynamics PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_dynamics PUBLIC rotorguard_config rotorguard_labels Eigen3::Eigen
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunnonlinsolfixedpoint)
rotorguard_gtest(dynamics_test SOURCES tests/physics_test.cpp tests/fault_test.cpp tests/wind_test.cpp tests/battery_test.cpp tests/imu_pipeline_test.cpp tests/vehicle_family_test.cpp LIBS rotorguard_dynamics)
