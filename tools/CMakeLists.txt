# Command-line tools.
add_executable(glcave-fdp glcave_fdp.cpp)
target_link_libraries(glcave-fdp PRIVATE glcave_common glcave_protocol PkgConfig::SODIUM)
add_executable(glcave-stream glcave_stream.cpp)
target_link_libraries(glcave-stream PRIVATE glcave_common glcave_protocol)
# Folder-of-PNG comparison, shared by glcave-compare and `glcave compare`.
add_library(glcave_compare_dirs STATIC compare_dirs.cpp)
target_link_libraries(glcave_compare_dirs PUBLIC glcave_common)
add_executable(glcave-compare glcave_compare.cpp)
target_link_libraries(glcave-compare PRIVATE glcave_compare_dirs)
# glcave record|info|replay|compare (docs/gl-stream.md). replay needs the display back ends
# (target glcave_display, slave/display_*.cpp); without them it says so and exits 2.
add_executable(glcave glcave.cpp glcave_run.cpp)
target_link_libraries(glcave PRIVATE glcave_glmodel glcave_glcs glcave_protocol glcave_compare_dirs glcave_common)
if(TARGET glcave_display)
  target_link_libraries(glcave PRIVATE glcave_replay glcave_display)
  target_compile_definitions(glcave PRIVATE GLCAVE_HAVE_DISPLAY=1)
endif()
add_dependencies(glcave glcave_netdriver)
