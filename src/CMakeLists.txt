add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(learn)
add_subdirectory(harness)
