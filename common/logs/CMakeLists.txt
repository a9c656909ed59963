# Readers of other systems' flight logs (PX4 ULog, ArduPilot DataFlash) and a ULog writer: bytes
# in, typed samples out, every refusal with its byte offset.
add_library(rotorguard_logs STATIC ulog.cpp ulog_writer.cpp dataflash.cpp)
rotorguard_target(rotorguard_logs)
target_include_directories(rotorguard_logs PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(rotorguard_logs PUBLIC fmt::fmt)
rotorguard_gtest(logs_test SOURCES tests/ulog_test.cpp tests/dataflash_test.cpp LIBS rotorguard_logs)
