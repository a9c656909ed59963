# Every sample type is defined once here and generated into the build tree by
# fastddsgen at build time; nothing generated is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(IDL_FILES Imu VehicleState MotorCommand Mission VehicleEvent Lockstep GroundTruth FaultCommand GainCommand Record Scenario
              Detection FaultStatus)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(GEN_SOURCES)
foreach(name ${IDL_FILES})
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(outs ${GEN_DIR}/${name}.cxx ${GEN_DIR}/${name}PubSubTypes.cxx
           ${GEN_DIR}/${name}.h ${GEN_DIR}/${name}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
    COMMAND ${FASTDDSGEN} -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${GEN_DIR} ${idl} > ${GEN_DIR}/${name}.log
    DEPENDS ${idl} ${CMAKE_CURRENT_SOURCE_DIR}/VehicleState.idl ${CMAKE_CURRENT_SOURCE_DIR}/MotorCommand.idl
            ${CMAKE_CURRENT_SOURCE_DIR}/GroundTruth.idl ${CMAKE_CURRENT_SOURCE_DIR}/Imu.idl
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND GEN_SOURCES ${GEN_DIR}/${name}.cxx ${GEN_DIR}/${name}PubSubTypes.cxx)
endforeach()
add_library(rotorguard_idl STATIC ${GEN_SOURCES})
target_include_directories(rotorguard_idl SYSTEM PUBLIC ${GEN_DIR})
target_link_libraries(rotorguard_idl PUBLIC fastcdr fastrtps)
set_target_properties(rotorguard_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
rotorguard_instrument(rotorguard_idl)

# Other systems' sample types (idl/foreign/), under their ROS 2 DDS names:
# PX4's uXRCE-DDS topics (px4_msgs) and ArduPilot's AP_DDS IMU (sensor_msgs
# and what it includes). Each file is generated into gen_foreign/<its
# directory>, so that the generated headers include each other by the same
# paths as the IDL files do ("std_msgs/msg/Header.h"); fastddsgen also writes
# the types an IDL file includes beside it, which are left uncompiled (each
# type is compiled once, from its own file's output).
set(FOREIGN_IDL_FILES builtin_interfaces/msg/Time std_msgs/msg/Header geometry_msgs/msg/Quaternion
                      geometry_msgs/msg/Vector3 sensor_msgs/msg/Imu px4_msgs/msg/SensorCombined px4_msgs/msg/VehicleImu
                      px4_msgs/msg/VehicleLandDetected px4_msgs/msg/ActuatorMotors)
set(FOREIGN_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen_foreign)
set(FOREIGN_SOURCES)
file(GLOB_RECURSE FOREIGN_IDL_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foreign/*.idl)
foreach(rel ${FOREIGN_IDL_FILES})
  get_filename_component(dir ${rel} DIRECTORY)
  get_filename_component(name ${rel} NAME)
  set(out ${FOREIGN_GEN_DIR}/${dir})
  set(outs ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN} -replace -I ${CMAKE_CURRENT_SOURCE_DIR}/foreign -d ${out}
            ${CMAKE_CURRENT_SOURCE_DIR}/foreign/${rel}.idl > ${out}/${name}.log
    DEPENDS ${FOREIGN_IDL_DEPENDS}
    COMMENT "fastddsgen foreign/${rel}.idl"
    VERBATIM)
  list(APPEND FOREIGN_SOURCES ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
endforeach()
add_library(rotorguard_foreign_idl STATIC ${FOREIGN_SOURCES})
target_include_directories(rotorguard_foreign_idl SYSTEM PUBLIC ${FOREIGN_GEN_DIR})
target_link_libraries(rotorguard_foreign_idl PUBLIC fastcdr fastrtps)
set_target_properties(rotorguard_foreign_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
rotorguard_instrument(rotorguard_foreign_idl)
