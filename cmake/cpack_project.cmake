# Read by cpack when it packages (CPACK_PROJECT_CONFIG_FILE in CMakeLists.txt).
if(CPACK_ROTORGUARD_CNN_NATIVE)
  message(WARNING "rotorguard: this package's CNN kernels are built for the build machine's CPU "
                  "(ROTORGUARD_CNN_NATIVE=ON) and may not run on another x86-64; for a portable package "
                  "configure with -DROTORGUARD_CNN_NATIVE=OFF and build again")
endif()
