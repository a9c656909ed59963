# Every sample type is defined once here and generated into the build tree by
# fastddsgen at build time; nothing generated is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(IDL_FILES Imu VehicleState MotorCommand Mission VehicleEvent Lockstep GroundTruth FaultCommand GainCommand Record Scenario
              Detection)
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
