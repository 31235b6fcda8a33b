add_subdirectory(apps)
add_subdirectory(fuzz)
add_subdirectory(bench)
add_subdirectory(net)
