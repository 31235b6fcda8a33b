# slave/: the replaying side. Each section below is one library and its tests.

# display back ends (glcave_display)
# Headless EGL and OSMesa (display.h). No libGL/libOpenGL: GL is reached through
# getProcAddress; libOSMesa is dlopen()ed at run time (display_osmesa.cpp says why).
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)  # headers only
add_library(glcave_display STATIC display.cpp display_gl.cpp display_egl.cpp display_osmesa.cpp)
target_include_directories(glcave_display PUBLIC ${CMAKE_SOURCE_DIR} PRIVATE ${OSMESA_INCLUDE_DIRS})
target_link_libraries(glcave_display PUBLIC glcave_common PkgConfig::EGL ${CMAKE_DL_LIBS})
# The window back end (GLFW on X11), when libglfw3-dev is there.
pkg_check_modules(GLFW IMPORTED_TARGET glfw3)
if(GLFW_FOUND)
  target_sources(glcave_display PRIVATE display_glfw.cpp)
  target_link_libraries(glcave_display PRIVATE PkgConfig::GLFW)
  target_compile_definitions(glcave_display PRIVATE GLCAVE_HAVE_GLFW=1)
endif()
add_executable(glcave_display_test display_test.cpp)
target_link_libraries(glcave_display_test PRIVATE glcave_display GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_display_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "gl")

# replayer of the GL stream (glcave_replay)
add_library(glcave_replay STATIC replayer.cpp replay_file.cpp wall_view.cpp screen_targets.cpp eye_passes.cpp ${GLCAVE_GEN_DIR}/replay_decode.cpp)
add_dependencies(glcave_replay glcave_glgen)
target_include_directories(glcave_replay PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_replay PUBLIC glcave_glmodel glcave_glcs glcave_protocol glcave_journal)
set_source_files_properties(${GLCAVE_GEN_DIR}/replay_decode.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-variable")

add_executable(glcave_replay_test replayer_test.cpp eye_passes_test.cpp wall_view_test.cpp
               screen_targets_test.cpp)
target_link_libraries(glcave_replay_test PRIVATE glcave_replay GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_replay_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# glcave-slave: FDP receiver + NOGLP frames + the replayer + a display (slave_main.cpp);
# frame dumps are PNG (common/image_io.h).
target_link_libraries(glcave_replay PUBLIC glcave_common glcave_cave)
add_executable(glcave-slave slave_main.cpp status_reporter.cpp late_join.cpp)
target_link_libraries(glcave-slave PRIVATE glcave_replay glcave_display glcave_common)

# CAVE projection: the program's matrix stacks and the wall's substitute (glcave_cave)
add_library(glcave_cave STATIC matrix_tracker.cpp)
target_include_directories(glcave_cave PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_cave PUBLIC glcave_common)
add_executable(glcave_cave_test matrix_tracker_test.cpp)
target_link_libraries(glcave_cave_test PRIVATE glcave_cave GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_cave_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
