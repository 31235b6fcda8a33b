add_subdirectory(fuzz)
add_subdirectory(bench)
add_subdirectory(net)
add_subdirectory(e2e)
