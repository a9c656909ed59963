add_subdirectory(launch)
add_subdirectory(echo)
add_subdirectory(campaign)
add_subdirectory(export)
