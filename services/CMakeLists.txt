add_subdirectory(plant)
add_subdirectory(controller)
add_subdirectory(fault_injector)
add_subdirectory(recorder)
