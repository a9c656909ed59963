# libFuzzer targets (ROTORGUARD_FUZZ=ON, clang): the YAML configuration and
# scenario loaders, the model loader, every sample decoder, the readers of
# other systems' flight logs and the compact recording's chunk decoder. Their seed
# corpora are fuzz/corpus/<target>/; deploy/fuzz.sh runs each for a bounded time.
function(rotorguard_fuzzer name)
  add_executable(${name} ${name}.cpp)
  rotorguard_target(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY ROTORGUARD_FUZZERS ${name})
endfunction()

rotorguard_fuzzer(fuzz_config rotorguard_plant_core rotorguard_control rotorguard_dynamics
                  rotorguard_scenario rotorguard_launch_core)
rotorguard_fuzzer(fuzz_scenario rotorguard_scenario)
rotorguard_fuzzer(fuzz_model rotorguard_model ZLIB::ZLIB)
rotorguard_fuzzer(fuzz_samples rotorguard_dds rotorguard_idl rotorguard_inference_core rotorguard_foreign_idl)
rotorguard_fuzzer(fuzz_ulog rotorguard_logs)
rotorguard_fuzzer(fuzz_dataflash rotorguard_logs)
rotorguard_fuzzer(fuzz_import rotorguard_import_core)
rotorguard_fuzzer(fuzz_chunk rotorguard_recording)
# Writes fuzz_ulog's and fuzz_dataflash's seeds (built logs, not kept in the
# repository); deploy/fuzz.sh runs it.
add_executable(make_log_seeds make_log_seeds.cpp)
rotorguard_target(make_log_seeds)
target_include_directories(make_log_seeds PRIVATE ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(make_log_seeds PRIVATE rotorguard_recording)
set_target_properties(make_log_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
get_property(fuzzers GLOBAL PROPERTY ROTORGUARD_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers} make_log_seeds)

# Regenerates fuzz_samples' seeds (see its file comment); not a fuzzer.
add_executable(make_sample_seeds make_sample_seeds.cpp)
rotorguard_target(make_sample_seeds)
target_link_libraries(make_sample_seeds PRIVATE rotorguard_dds rotorguard_idl rotorguard_inference_core rotorguard_foreign_idl)
set_target_properties(make_sample_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
