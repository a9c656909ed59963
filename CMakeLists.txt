cmake_minimum_required(VERSION 3.22)
project(rotorguard VERSION 0.1.0 LANGUAGES CXX)

# Fast DDS 2.9's fastddsgen output (and -typeobject code) is C++17; the whole
# project uses one standard so generated headers and our code agree.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROTORGUARD_BUILD_TESTS "Build unit and integration tests" ON)
option(ROTORGUARD_BUILD_BENCH "Build benchmarks" ON)
option(ROTORGUARD_SANITIZE "Sanitizers to enable (e.g. address,undefined or thread)" "")
# libFuzzer targets (fuzz/): needs clang (CC=clang CXX=clang++); every target is
# then built with coverage instrumentation (-fsanitize=fuzzer-no-link).
option(ROTORGUARD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(ROTORGUARD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ROTORGUARD_FUZZ needs clang: configure with CC=clang CXX=clang++ (Debian package clang)")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(RotorguardTarget)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial sunnonlinsolfixedpoint)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(SQLiteCpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)

# Source and install locations of the shipped configuration, compiled in so that
# binaries find config/ from the build tree and from an installed prefix.
set(ROTORGUARD_SOURCE_CONFIG_DIR ${CMAKE_SOURCE_DIR}/config)

if(ROTORGUARD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tools)

if(ROTORGUARD_BUILD_TESTS)
  add_subdirectory(tests)
  get_property(ROTORGUARD_UNIT_TESTS GLOBAL PROPERTY ROTORGUARD_UNIT_TESTS)
  add_custom_target(unit_tests DEPENDS ${ROTORGUARD_UNIT_TESTS})
endif()

# cmake --install: the binaries, the shipped configuration (models, profiles,
# vehicles, scenarios) where the binaries look for it (<prefix>/share/rotorguard,
# util::resolve_shipped), systemd units (templated: one instance per share of
# the vehicles) and their environment file. cpack -G DEB makes the package.
include(GNUInstallDirs)
set(ROTORGUARD_PROGRAMS rotorguard-plant rotorguard-controller rotorguard-fault-injector rotorguard-recorder
    rotorguard-inference rotorguard-launch rotorguard-echo rotorguard-monitor rotorguard-campaign rotorguard-export
    rotorguard-train rotorguard-eval rotorguard-import rotorguard-replay rotorguard-fit)
install(TARGETS ${ROTORGUARD_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rotorguard/config)
file(GLOB ROTORGUARD_UNITS deploy/systemd/*.service deploy/systemd/*.target)
install(FILES ${ROTORGUARD_UNITS} DESTINATION lib/systemd/system)
install(FILES deploy/systemd/rotorguard.sysusers DESTINATION lib/sysusers.d RENAME rotorguard.conf)
# The units read /etc/rotorguard/rotorguard.env; the package's postinst puts
# this template there when there is none (copy it by hand after cmake --install).
install(FILES deploy/systemd/rotorguard.env DESTINATION ${CMAKE_INSTALL_DATADIR}/rotorguard)
# DDS Security: the script that makes a CA, the identities, the signed
# governance and permissions, and the table of who may do what.
install(PROGRAMS deploy/security/make_pki.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/rotorguard/security)
install(FILES deploy/security/permissions.tsv DESTINATION ${CMAKE_INSTALL_DATADIR}/rotorguard/security)

set(CPACK_PACKAGE_NAME rotorguard)
set(CPACK_PACKAGE_CONTACT "rotorguard developers <rotorguard@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Real-time rotor fault detection for quadcopters from IMU data (Fast DDS, 1D CNN)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fastdds-tools, openssl")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_SOURCE_DIR}/deploy/systemd/postinst)
set(CPACK_GENERATOR DEB)
# cpack warns when it packages CNN kernels built for this machine's CPU
# (ROTORGUARD_CNN_NATIVE, on by default): such a package may stop with an
# illegal instruction on another x86-64.
set(CPACK_ROTORGUARD_CNN_NATIVE ${ROTORGUARD_CNN_NATIVE})
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_SOURCE_DIR}/cmake/cpack_project.cmake)
include(CPack)
if(ROTORGUARD_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(ROTORGUARD_FUZZ)
  add_subdirectory(fuzz)
endif()

# docs/config-reference.md: every binary's --print-schema (tools/config_reference.sh).
# The committed copy lists the binaries of a build with benchmarks.
add_custom_target(config_reference_update
  COMMAND sh -c "sh '${CMAKE_SOURCE_DIR}/tools/config_reference.sh' '${CMAKE_BINARY_DIR}/bin' > '${CMAKE_SOURCE_DIR}/docs/config-reference.md'"
  COMMENT "docs/config-reference.md from every binary's --print-schema"
  VERBATIM)
if(ROTORGUARD_BUILD_TESTS AND ROTORGUARD_BUILD_BENCH)
  add_test(NAME config_reference_is_current
           COMMAND sh ${CMAKE_SOURCE_DIR}/tools/config_reference.sh --check ${CMAKE_BINARY_DIR}/bin
                   ${CMAKE_SOURCE_DIR}/docs/config-reference.md)
endif()
