# Command-line tools.
add_executable(glcave-fdp glcave_fdp.cpp)
target_link_libraries(glcave-fdp PRIVATE glcave_common glcave_protocol PkgConfig::SODIUM)
add_executable(glcave-stream glcave_stream.cpp)
target_link_libraries(glcave-stream PRIVATE glcave_common glcave_protocol)
add_executable(glcave-compare glcave_compare.cpp)
target_link_libraries(glcave-compare PRIVATE glcave_common)
