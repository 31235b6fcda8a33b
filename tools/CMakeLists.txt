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
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
add_executable(glcave glcave.cpp glcave_run.cpp glcave_trackers.cpp)
target_link_libraries(glcave PRIVATE glcave_glmodel glcave_glcs glcave_protocol glcave_compare_dirs glcave_common PkgConfig::HIDAPI glcave_console)
if(TARGET glcave_display)
  target_link_libraries(glcave PRIVATE glcave_replay glcave_display)
  target_compile_definitions(glcave PRIVATE GLCAVE_HAVE_DISPLAY=1)
endif()
add_dependencies(glcave glcave_netdriver)

# glcave trackers --decode on recorded OSVR HDK reports: the expected poses, in order.
add_test(NAME tools.trackers_decode
         COMMAND glcave trackers --decode osvr-hdk ${CMAKE_SOURCE_DIR}/tests/data/osvr_hdk_reports.hex)
set_tests_properties(tools.trackers_decode PROPERTIES LABELS "unit" PASS_REGULAR_EXPRESSION
  "4: orientation x 0.0000 y 0.0000 z -?0.0000 w 1.0000\n5: orientation x 0.0000 y 0.7071 z -?0.0000 w 0.7071\n6: orientation x 0.0000 y 0.0000 z -0.7071 w 0.7071")
add_subdirectory(console)
