# slave/: the replayer of the GL stream (glcave_replay) and, once merged, the display back
# ends (display_*.cpp: another tree).
add_library(glcave_replay STATIC replayer.cpp replay_file.cpp ${GLCAVE_GEN_DIR}/replay_decode.cpp)
add_dependencies(glcave_replay glcave_glgen)
target_include_directories(glcave_replay PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_replay PUBLIC glcave_glmodel glcave_glcs glcave_protocol)
set_source_files_properties(${GLCAVE_GEN_DIR}/replay_decode.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-variable")

add_executable(glcave_replay_test replayer_test.cpp)
target_link_libraries(glcave_replay_test PRIVATE glcave_replay GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_replay_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# Throwaway: replays a .glcs into a minimal EGL pbuffer until the real back ends are merged.
add_executable(glcave_replay_smoke testing/egl_smoke_display.cpp)
target_link_libraries(glcave_replay_smoke PRIVATE glcave_replay EGL)
