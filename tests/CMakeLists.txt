# Integration tests: real rotorguard processes over Fast DDS. Each test uses its
# own DDS domain so that ctest can run them in parallel.
add_library(rotorguard_test_support INTERFACE)
target_include_directories(rotorguard_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(rotorguard_test_support INTERFACE rotorguard_process)
target_compile_definitions(rotorguard_test_support INTERFACE
  ROTORGUARD_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  ROTORGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

find_package(nlohmann_json 3 REQUIRED)
# Each flight starts four processes; on a 2-core CI machine two flights (or a
# flight and other tests) at once starve each other's lockstep and real-time
# loops, so they run one at a time.
rotorguard_gtest(flight_integration_test
  SOURCES integration/flight_test.cpp
  LIBS rotorguard_test_support nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(flight_integration_test rotorguard-plant rotorguard-controller rotorguard-echo
  rotorguard-fault-injector rotorguard-launch)

rotorguard_gtest(recording_integration_test
  SOURCES integration/recording_test.cpp
  LIBS rotorguard_test_support rotorguard_dds nlohmann_json::nlohmann_json rotorguard_recording SQLiteCpp
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(recording_integration_test rotorguard-plant rotorguard-controller rotorguard-echo
  rotorguard-fault-injector rotorguard-recorder)

rotorguard_gtest(fault_reaction_integration_test
  SOURCES integration/fault_reaction_test.cpp
  LIBS rotorguard_test_support rotorguard_dds SQLiteCpp nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(fault_reaction_integration_test rotorguard-plant rotorguard-controller rotorguard-inference
  rotorguard-fault-injector rotorguard-recorder rotorguard-campaign rotorguard-eval)

rotorguard_gtest(campaign_integration_test
  SOURCES integration/campaign_test.cpp
  LIBS rotorguard_test_support rotorguard_dynamics rotorguard_dataset rotorguard_recording SQLiteCpp
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(campaign_integration_test rotorguard-campaign)

rotorguard_gtest(train_eval_integration_test
  SOURCES integration/train_eval_test.cpp
  LIBS rotorguard_test_support rotorguard_recording rotorguard_model nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(train_eval_integration_test rotorguard-train rotorguard-eval)

rotorguard_gtest(bad_input_test
  SOURCES integration/bad_input_test.cpp
  LIBS rotorguard_test_support)
add_dependencies(bad_input_test rotorguard-plant rotorguard-controller rotorguard-launch rotorguard-recorder
  rotorguard-inference rotorguard-eval)

rotorguard_gtest(step_response_test
  SOURCES step_response_test.cpp
  LIBS rotorguard_plant_core rotorguard_control)

rotorguard_gtest(imbalance_spectrum_test
  SOURCES imbalance_spectrum_test.cpp
  LIBS rotorguard_plant_core rotorguard_control)

rotorguard_gtest(fault_signature_test
  SOURCES fault_signature_test.cpp
  LIBS rotorguard_plant_core rotorguard_control)

# The shipped model (config/models/default.rgm) against its preset and on fresh
# flights flown by rotorguard-campaign.
rotorguard_gtest(shipped_model_test
  SOURCES integration/shipped_model_test.cpp
  LIBS rotorguard_test_support rotorguard_model rotorguard_train_core nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(shipped_model_test rotorguard-campaign rotorguard-eval)

rotorguard_gtest(inference_integration_test
  SOURCES integration/inference_test.cpp
  LIBS rotorguard_test_support rotorguard_dds rotorguard_recording SQLiteCpp nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(inference_integration_test rotorguard-plant rotorguard-controller rotorguard-fault-injector
  rotorguard-recorder rotorguard-inference rotorguard-eval)

# The main job (config/demo.yaml) in real time, 34 s of flight.
rotorguard_gtest(demo_test
  SOURCES integration/demo_test.cpp
  LIBS rotorguard_test_support rotorguard_recording SQLiteCpp nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(demo_test rotorguard-launch rotorguard-plant rotorguard-controller rotorguard-fault-injector
  rotorguard-recorder rotorguard-inference rotorguard-monitor)

# Two inference processes and two recorders split 32 vehicles (content filters).
rotorguard_gtest(shared_work_integration_test
  SOURCES integration/shared_work_test.cpp
  LIBS rotorguard_test_support rotorguard_dds rotorguard_recording SQLiteCpp
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(shared_work_integration_test rotorguard-plant rotorguard-controller rotorguard-recorder
  rotorguard-inference)

# Plant, controller, inference and recorder on four network namespaces (root).
rotorguard_gtest(multi_host_integration_test
  SOURCES integration/multi_host_test.cpp
  LIBS rotorguard_test_support rotorguard_recording SQLiteCpp
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(multi_host_integration_test rotorguard-plant rotorguard-controller rotorguard-recorder
  rotorguard-inference)

# The Debian package's contents against what its units and configs name.
add_test(NAME package_test COMMAND ${CMAKE_SOURCE_DIR}/tests/package/package_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(package_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)

# Two fleets on one domain, separated by the topic prefix; and what
# rotorguard-echo prints of a test writer's samples (the fault status).
rotorguard_gtest(naming_integration_test
  SOURCES integration/naming_test.cpp
  LIBS rotorguard_test_support rotorguard_dds nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(naming_integration_test rotorguard-fault-injector rotorguard-echo)

# A late joiner of a latched stream whose first reader lost the history
# renews its reader and gets it.
rotorguard_gtest(latched_integration_test
  SOURCES integration/latched_test.cpp
  LIBS rotorguard_test_support rotorguard_dds
  PROPERTIES RUN_SERIAL TRUE)

# A stalled and a dead controller against the plant's failsafe, in real time.
rotorguard_gtest(process_faults_integration_test
  SOURCES integration/process_faults_test.cpp
  LIBS rotorguard_test_support rotorguard_dds
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(process_faults_integration_test rotorguard-plant rotorguard-controller rotorguard-inference
  rotorguard-fault-injector
  rotorguard-monitor)

# DDS Security: certificates made by deploy/security/make_pki.sh (openssl);
# intruders without a certificate, from another CA, or without the permission.
rotorguard_gtest(security_integration_test
  SOURCES integration/security_test.cpp
  LIBS rotorguard_test_support rotorguard_dds
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(security_integration_test rotorguard-plant rotorguard-controller rotorguard-fault-injector)

# Lossy links between four network namespaces (nftables, or tc netem where the
# kernel has it): reliable topics lose nothing, inference accuracy measured.
rotorguard_gtest(network_faults_integration_test
  SOURCES integration/network_faults_test.cpp
  LIBS rotorguard_test_support rotorguard_recording SQLiteCpp
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(network_faults_integration_test rotorguard-plant rotorguard-controller rotorguard-recorder
  rotorguard-inference rotorguard-fault-injector)

# PX4's and ArduPilot's own IMU topics into rotorguard-inference --source px4 /
# ardupilot: test publishers of their exact types and topic names (from
# idl/foreign/), replaying a failure flight flown in the test with the
# autopilots' timing; and a Cyclone DDS writer (Debian's cyclonedds-dev: idlc
# and ddsc) of PX4's type, so that the wire is the contract. Without Cyclone
# DDS that case is skipped.
rotorguard_gtest(autopilot_input_test
  SOURCES integration/autopilot_input_test.cpp
  LIBS rotorguard_test_support rotorguard_inference_node rotorguard_foreign_idl rotorguard_recording SQLiteCpp
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(autopilot_input_test rotorguard-plant rotorguard-controller rotorguard-fault-injector
  rotorguard-recorder rotorguard-inference rotorguard-replay)
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND AND ROTORGUARD_BUILD_TESTS)
  enable_language(C)
  add_executable(px4-cyclone-writer cyclone/px4_sensor_combined_writer.c)
  idlc_generate(TARGET px4_cyclone_idl FILES ${CMAKE_SOURCE_DIR}/idl/foreign/px4_msgs/msg/SensorCombined.idl
                DEFAULT_EXTENSIBILITY final)
  target_link_libraries(px4-cyclone-writer PRIVATE px4_cyclone_idl CycloneDDS::ddsc)
  set_target_properties(px4-cyclone-writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_dependencies(autopilot_input_test px4-cyclone-writer)
  target_compile_definitions(autopilot_input_test PRIVATE
    ROTORGUARD_CYCLONE_WRITER="${CMAKE_BINARY_DIR}/tests/px4-cyclone-writer")
endif()

# ROS 2 names (--ros2-names also|only): readers of the types ROS 2 makes from
# the committed ros2/rotorguard_msgs (their DDS IDL derived from the .msg files
# by rotorguard-ros2-msgs --dds-idl, as rosidl does, compiled here by
# fastddsgen with TypeObjects) against a real plant and controller.
file(GLOB ROTORGUARD_ROS2_MSG_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/ros2/rotorguard_msgs/msg/*.msg)
set(ROS2_TEST_IDL_DIR ${CMAKE_CURRENT_BINARY_DIR}/ros2_idl)
set(ROS2_TEST_IDL_SOURCES ${ROS2_TEST_IDL_DIR}/rotorguard_msgs.cxx ${ROS2_TEST_IDL_DIR}/rotorguard_msgsPubSubTypes.cxx
    ${ROS2_TEST_IDL_DIR}/rotorguard_msgsTypeObject.cxx)
add_custom_command(
  OUTPUT ${ROS2_TEST_IDL_SOURCES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ROS2_TEST_IDL_DIR}
  COMMAND rotorguard-ros2-msgs --dds-idl ${ROS2_TEST_IDL_DIR}/rotorguard_msgs.idl
          --msg-dir ${CMAKE_SOURCE_DIR}/ros2/rotorguard_msgs/msg
  COMMAND ${FASTDDSGEN} -replace -typeobject -d ${ROS2_TEST_IDL_DIR} ${ROS2_TEST_IDL_DIR}/rotorguard_msgs.idl
          > ${ROS2_TEST_IDL_DIR}/fastddsgen.log
  DEPENDS rotorguard-ros2-msgs ${ROTORGUARD_ROS2_MSG_FILES}
  COMMENT "rotorguard_msgs' DDS types from ros2/rotorguard_msgs/msg"
  VERBATIM)
add_library(rotorguard_ros2_test_idl STATIC ${ROS2_TEST_IDL_SOURCES})
target_include_directories(rotorguard_ros2_test_idl SYSTEM PUBLIC ${ROS2_TEST_IDL_DIR})
target_link_libraries(rotorguard_ros2_test_idl PUBLIC fastcdr fastrtps)
rotorguard_instrument(rotorguard_ros2_test_idl)
rotorguard_gtest(ros2_names_integration_test
  SOURCES integration/ros2_names_test.cpp
  LIBS rotorguard_test_support rotorguard_ros2_test_idl rotorguard_dds
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(ros2_names_integration_test rotorguard-plant rotorguard-controller rotorguard-echo)

# rotorguard-fit on a nominal campaign flight of a vehicle of known parameters.
rotorguard_gtest(fit_integration_test
  SOURCES integration/fit_test.cpp
  LIBS rotorguard_test_support rotorguard_dynamics
  PROPERTIES RUN_SERIAL TRUE)
add_dependencies(fit_integration_test rotorguard-campaign rotorguard-fit rotorguard-export)
