# One place for warnings, standard and sanitizer options of every rotorguard target.
function(rotorguard_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wno-unused-parameter)
  if(ROTORGUARD_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${ROTORGUARD_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=${ROTORGUARD_SANITIZE})
  endif()
endfunction()

# rotorguard_gtest(<name> SOURCES a.cpp ... LIBS lib ... [PROPERTIES k v ...]): a GoogleTest binary
# registered with ctest (one ctest entry per TEST). Unit tests live beside their
# code in <lib>/tests/.
function(rotorguard_gtest name)
  if(NOT ROTORGUARD_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  rotorguard_target(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 30
                       TEST_PREFIX "${name}." PROPERTIES ${T_PROPERTIES})
endfunction()
