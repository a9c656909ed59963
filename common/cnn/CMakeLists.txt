# rotorguard_cnn: a small deterministic 1D-CNN (float32 on Eigen; a double
# instantiation of the same code for the gradient checks) and its trainer.
add_library(rotorguard_cnn STATIC layer_spec.cpp layers.cpp network.cpp optimizer.cpp worker_pool.cpp trainer.cpp
  streaming.cpp)
rotorguard_target(rotorguard_cnn)
target_include_directories(rotorguard_cnn PUBLIC ${CMAKE_SOURCE_DIR}/common)
# Eigen stays private: no public header includes it.
target_link_libraries(rotorguard_cnn PUBLIC Threads::Threads PRIVATE Eigen3::Eigen)

# The kernels with the build machine's vector instructions (AVX2/AVX-512, FMA):
# training runs about 2.4x faster (README, "The CNN"), and PyTorch picks the same
# instructions at run time. On by default for a build that runs where it was
# built (deploy/build.sh, deploy/test.sh); a package for other machines is
# configured with -DROTORGUARD_CNN_NATIVE=OFF. Results differ in the last bits
# between the two (FMA contracts the sums), so a seed reproduces a model bit for
# bit within one kind of build. Eigen's float kernels are instantiated only
# here, so no portable copy competes at link time.
option(ROTORGUARD_CNN_NATIVE "Compile the CNN kernels with -march=native (OFF for a portable package)" ON)
if(ROTORGUARD_CNN_NATIVE)
  target_compile_options(rotorguard_cnn PRIVATE -march=native)
  # GCC 12's AVX-512 intrinsics (avx512fintrin.h: `__Y`, an "undefined" register
  # its _mm512_undefined_* helpers leave unset on purpose) set off hundreds of
  # false (maybe-)uninitialized warnings in Eigen's packet code (GCC bug
  # 105593, fixed in later releases). clang's own checks still cover this
  # code in the sanitizer build.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(rotorguard_cnn PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
  message(STATUS "rotorguard: CNN kernels for this machine's CPU (-march=native); "
                 "-DROTORGUARD_CNN_NATIVE=OFF for a package that runs on any x86-64")
endif()

rotorguard_gtest(cnn_test
  SOURCES tests/gradient_test.cpp tests/network_test.cpp tests/trainer_test.cpp tests/allocation_test.cpp
    tests/streaming_test.cpp
  LIBS rotorguard_cnn rotorguard_test_support)

if(ROTORGUARD_BUILD_BENCH)
  add_executable(rotorguard-bench-cnn bench/cnn_bench.cpp)
  rotorguard_target(rotorguard-bench-cnn)
  target_link_libraries(rotorguard-bench-cnn PRIVATE rotorguard_cnn rotorguard_config)
endif()
