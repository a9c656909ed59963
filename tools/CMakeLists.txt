if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/launch/CMakeLists.txt)
  add_subdirectory(launch)
endif()
