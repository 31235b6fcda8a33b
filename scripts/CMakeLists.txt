# glcave-host: the JavaScript scripting host (Duktape) and its plugin loader.
pkg_check_modules(DUKTAPE REQUIRED IMPORTED_TARGET duktape)
find_package(TinyGLTF REQUIRED)
find_package(glm REQUIRED)
add_library(glcave_host STATIC host/script_host.cpp host/gltf_scene.cpp host/gltf_material.cpp
                               host/gl_renderer.cpp
                               host/scene_graph.cpp host/input.cpp host/wall_reference.cpp)
target_include_directories(glcave_host PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_host PUBLIC PkgConfig::DUKTAPE glm::glm TinyGLTF::TinyGLTF glcave_common glcave_cave
                                         ${CMAKE_DL_LIBS})

add_executable(glcave-host host/host_main.cpp)
target_link_libraries(glcave-host PRIVATE glcave_host glcave_display glcave_common)
# --window: GLFW's keyboard and mouse callbacks on the display's window (slave/display_glfw.cpp).
pkg_check_modules(GLFW IMPORTED_TARGET glfw3)
if(GLFW_FOUND)
  target_sources(glcave-host PRIVATE host/host_window.cpp)
  target_compile_definitions(glcave-host PRIVATE GLCAVE_HOST_GLFW)
  target_link_libraries(glcave-host PRIVATE PkgConfig::GLFW)
endif()

# Unit tests of the host's C++ parts (events file, tracker specs, scene graph).
add_executable(glcave_host_test host/input_test.cpp host/scene_graph_test.cpp
                                host/gltf_material_test.cpp host/wall_reference_test.cpp)
target_link_libraries(glcave_host_test PRIVATE glcave_host GTest::gtest GTest::gtest_main)
target_compile_definitions(glcave_host_test PRIVATE GLCAVE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(glcave_host_test TEST_PREFIX host. DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# Script API tests written in JavaScript: each runs headless and fails on a failed assert.
file(GLOB _js_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.js)
foreach(_t ${_js_tests})
  get_filename_component(_n ${_t} NAME_WE)
  add_test(NAME js.${_n} COMMAND glcave-host ${_t} --headless --frames 30 --strict
                                 --plugin-path ${CMAKE_BINARY_DIR}/tests/plugins)
  set_tests_properties(js.${_n} PROPERTIES LABELS "gl" TIMEOUT 60)
endforeach()
add_test(NAME js.bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/bad_input_test.sh
                                   $<TARGET_FILE:glcave-host> ${CMAKE_BINARY_DIR}/tests/plugins)
set_tests_properties(js.bad_input PROPERTIES LABELS "gl" TIMEOUT 60)

# Input: keyboard and mouse replayed from an events file, the head from a pose log, a hand fixed.
add_test(NAME js.input_events
         COMMAND glcave-host ${CMAKE_CURRENT_SOURCE_DIR}/tests/input_events.js --headless --frames 40
                 --strict --events ${CMAKE_CURRENT_SOURCE_DIR}/tests/assets/input_events.jsonl
                 --tracker log:${CMAKE_CURRENT_SOURCE_DIR}/tests/assets/head_poses.csv
                 --tracker left=fixed:0.3,1.2,-0.4)
set_tests_properties(js.input_events PROPERTIES LABELS "gl" TIMEOUT 60)
# Tracker from the shim's environment (what glcave run sets), --tracker winning where given.
add_test(NAME js.tracker_env
         COMMAND glcave-host ${CMAKE_CURRENT_SOURCE_DIR}/tests/tracker_env.js --headless --frames 5
                 --strict --tracker right=fixed:0,1,0)
set_tests_properties(js.tracker_env PROPERTIES LABELS "gl" TIMEOUT 60 ENVIRONMENT
                     "GLCAVE_HEAD=0.1,1.6,0.2;GLCAVE_HAND_LEFT=path;GLCAVE_HAND_RIGHT=0.3,1.1,-0.2")
# --window under a private Xvfb: frames, --events keys, real X key and mouse through GLFW.
add_test(NAME js.host_window COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/window_test.sh
                                     $<TARGET_FILE:glcave-host>)
set_tests_properties(js.host_window PROPERTIES LABELS "gl;e2e" TIMEOUT 120 SKIP_RETURN_CODE 77)
# Bad events files, tracker specs, light types and textures: one line each, no crash.
add_test(NAME js.host_input_bad COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/input_bad_test.sh
                                        $<TARGET_FILE:glcave-host>)
set_tests_properties(js.host_input_bad PROPERTIES LABELS "gl" TIMEOUT 60)
