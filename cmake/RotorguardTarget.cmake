# One place for warnings, standard and sanitizer options of every rotorguard target.

# Sanitizers and fuzzing coverage, for every target compiled from the project's
# sources, generated code (idl/) included.
function(rotorguard_instrument target)
  if(ROTORGUARD_SANITIZE)
    # Undefined behaviour fails the run like an ASan or TSan report, instead
    # of printing a line and going on.
    target_compile_options(${target} PRIVATE -fsanitize=${ROTORGUARD_SANITIZE} -fno-omit-frame-pointer
                           -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${ROTORGUARD_SANITIZE})
  endif()
  if(ROTORGUARD_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

function(rotorguard_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wno-unused-parameter)
  rotorguard_instrument(${target})
endfunction()

# rotorguard_gtest(<name> SOURCES a.cpp ... LIBS lib ... [PROPERTIES k v ...]): a GoogleTest binary
# registered with ctest (one ctest entry per TEST). Unit tests live beside their
# code in <lib>/tests/.
function(rotorguard_gtest name)
  if(NOT ROTORGUARD_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  # Beside their code (<lib>/tests/): unit tests of one piece, in-process, no
  # service started. ctest label `unit`, and the target `unit_tests` builds
  # them all (the sanitizer builds of deploy/test.sh run only those).
  set(props ${T_PROPERTIES})
  if(NOT CMAKE_CURRENT_SOURCE_DIR STREQUAL "${CMAKE_SOURCE_DIR}/tests")
    list(APPEND props LABELS unit)
    set_property(GLOBAL APPEND PROPERTY ROTORGUARD_UNIT_TESTS ${name})
  endif()
  add_executable(${name} ${T_SOURCES})
  rotorguard_target(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 30
                       TEST_PREFIX "${name}." PROPERTIES ${props})
endfunction()
