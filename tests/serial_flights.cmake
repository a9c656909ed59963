# Included by ctest after gtest_discover_tests registered the flight tests:
# mark every flight_integration_test.* test RUN_SERIAL.
get_property(_tests DIRECTORY PROPERTY TESTS)
foreach(_t ${_tests})
  if(_t MATCHES "^flight_integration_test\\.")
    set_tests_properties(${_t} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()
