find_package(glm REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(embree 3 REQUIRED)
pkg_check_modules(VLF_EGL REQUIRED IMPORTED_TARGET egl)
glcave_library(glcave_vlf ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET glcave_vlf)
  target_link_libraries(glcave_vlf PUBLIC glm::glm tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF
                                          ZLIB::ZLIB
                                          Threads::Threads embree PkgConfig::VLF_EGL glcave_common)
  if(TARGET glcave_vlf_test)
    target_compile_definitions(glcave_vlf_test PRIVATE
      GLCAVE_CORNELL_OBJ="${CMAKE_SOURCE_DIR}/../shared/assets/cornell-box/CornellBox-Original.obj"
      GLCAVE_VLF_SCENES="${CMAKE_SOURCE_DIR}/scripts/scenes"
      GLCAVE_OBJ_TO_GLTF="${CMAKE_CURRENT_SOURCE_DIR}/cli/obj_to_gltf.py")
  endif()
  add_executable(vlf cli/vlf_main.cpp)
  target_link_libraries(vlf PRIVATE glcave_vlf)
endif()

# GPU renderer tests (headless EGL, llvmpipe): label gl, as the other GL tests.
add_executable(glcave_vlf_gl_test gltest/render_gl_test.cpp)
target_link_libraries(glcave_vlf_gl_test PRIVATE glcave_vlf GTest::gtest GTest::gtest_main)
target_compile_definitions(glcave_vlf_gl_test PRIVATE
  GLCAVE_CORNELL_OBJ="${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj"
  GLCAVE_VLF_SCENES="${CMAKE_SOURCE_DIR}/scripts/scenes")
# The irradiance volume's GLSL snippet against its CPU evaluation (issue 8).
target_sources(glcave_vlf_gl_test PRIVATE gltest/irradiance_volume_gl_test.cpp)
gtest_discover_tests(glcave_vlf_gl_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "gl" TIMEOUT 120)

# The vlf command end to end and its bad-input messages (scripts/tests/vlf_cli_test.sh).
add_test(NAME vlf.cli COMMAND ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_cli_test.sh $<TARGET_FILE:vlf>
                              ${CMAKE_SOURCE_DIR}/scripts/scenes)
set_tests_properties(vlf.cli PROPERTIES LABELS "gl" TIMEOUT 120)
# vlf irradiance (the SH irradiance volume, issue 8) end to end and its bad-input messages.
add_test(NAME vlf.irradiance_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/irradiance_cli_test.sh $<TARGET_FILE:vlf>
                 ${CMAKE_SOURCE_DIR}/scripts/scenes)
set_tests_properties(vlf.irradiance_cli PROPERTIES LABELS "unit" TIMEOUT 120)
# vlf bleed: the colour bleeding from a dynamic object that the VLF does not model, measured by the
# path tracer (docs/vlf-dynamic.md): >= 0 per path, 0 for a black object, nearer is more, the hue.
add_test(NAME vlf.bleed_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/bleed_cli_test.sh $<TARGET_FILE:vlf>
                 ${CMAKE_SOURCE_DIR}/scripts/scenes)
set_tests_properties(vlf.bleed_cli PROPERTIES LABELS "unit" TIMEOUT 60)
# The planar mirror's caustic (the light it throws onto the floor) in the VLF, plain and --direct,
# against the reference path tracer and the geometry (docs/vlf.md, "Light from the mirror").
add_test(NAME vlf.caustic_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/caustic_cli_test.sh $<TARGET_FILE:vlf>)
set_tests_properties(vlf.caustic_cli PROPERTIES LABELS "unit" TIMEOUT 120)
# vlf views (the frame-time bench of docs/performance.md) end to end and its bad arguments.
add_test(NAME vlf.views_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/views_cli_test.sh $<TARGET_FILE:vlf>
                 ${CMAKE_SOURCE_DIR}/scripts/scenes)
set_tests_properties(vlf.views_cli PROPERTIES LABELS "gl" TIMEOUT 120)

# The glcave-host plugin libglcave_vlf.so, next to glcave-host (which searches its own folder).
add_library(glcave_vlf_plugin SHARED plugin/vlf_plugin.cpp plugin/vlf_dynamic_plugin.cpp)
target_link_libraries(glcave_vlf_plugin PRIVATE glcave_vlf)
set_target_properties(glcave_vlf_plugin PROPERTIES OUTPUT_NAME glcave_vlf
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/scripts)
add_test(NAME vlf.plugin COMMAND glcave-host ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_plugin.js
                                 --headless --frames 10 --strict
                                 --set scene=${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj
                                 --set out=${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(vlf.plugin PROPERTIES LABELS "gl" TIMEOUT 60)

# vlf.draw: the plugin draws into glcave-host's own frame (scripts/tests/vlf_draw.js), and that
# frame matches `vlf render` of the same .vlf and camera (scripts/tests/vlf_draw_compare.sh).
add_test(NAME js.vlf_draw COMMAND glcave-host ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_draw.js
                                 --headless --size 128x128 --strict
                                 --dump ${CMAKE_CURRENT_BINARY_DIR}/vlf_draw_dump
                                 --set scene=${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj
                                 --set out=${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(js.vlf_draw PROPERTIES LABELS "gl" TIMEOUT 60 FIXTURES_SETUP vlf_draw)
add_test(NAME vlf.draw_matches_render
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_draw_compare.sh $<TARGET_FILE:vlf>
                 $<TARGET_FILE:glcave-compare> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(vlf.draw_matches_render PROPERTIES LABELS "gl" TIMEOUT 60
                     FIXTURES_REQUIRED vlf_draw)
add_test(NAME js.vlf_draw_depth COMMAND glcave-host ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_draw_depth.js
                                       --headless --size 128x128 --strict
                                       --set scene=${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj
                                       --set out=${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(js.vlf_draw_depth PROPERTIES LABELS "gl" TIMEOUT 60)

# Dynamic objects in the VLF (docs/vlf-dynamic.md): soft shadows, reflections, the per-object
# switch; headless EGL like glcave_vlf_gl_test, label gl.
add_executable(glcave_vlf_dynamic_gl_test gltest/dynamic_shadow_test.cpp
                                          gltest/dynamic_reflection_test.cpp)
target_link_libraries(glcave_vlf_dynamic_gl_test PRIVATE glcave_vlf GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_vlf_dynamic_gl_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "gl"
                     TIMEOUT 120)

# glTF input and textured emitters through the vlf command (vlfplugin/cli/gltf_cli_test.sh).
add_test(NAME vlf.gltf_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/gltf_cli_test.sh $<TARGET_FILE:vlf>
                 ${CMAKE_SOURCE_DIR}/scripts/scenes ${CMAKE_CURRENT_SOURCE_DIR}/cli/obj_to_gltf.py)
set_tests_properties(vlf.gltf_cli PROPERTIES LABELS "unit" TIMEOUT 120)
# The plugin's vlf.bake on a glTF scene: the same script as vlf.plugin on the Cornell box
# converted to .glb (fixture), into its own folder.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gltf_plugin)
  add_test(NAME vlf.gltf_plugin_scene
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/obj_to_gltf.py
                   ${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj
                   ${CMAKE_CURRENT_BINARY_DIR}/gltf_plugin/cornell.glb)
  set_tests_properties(vlf.gltf_plugin_scene PROPERTIES LABELS "unit" TIMEOUT 30
                       FIXTURES_SETUP vlf_gltf_scene)
  add_test(NAME vlf.plugin_gltf COMMAND glcave-host ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_plugin.js
                                       --headless --frames 10 --strict
                                       --set scene=${CMAKE_CURRENT_BINARY_DIR}/gltf_plugin/cornell.glb
                                       --set out=${CMAKE_CURRENT_BINARY_DIR}/gltf_plugin)
  set_tests_properties(vlf.plugin_gltf PROPERTIES LABELS "gl" TIMEOUT 60
                       FIXTURES_REQUIRED vlf_gltf_scene)
  # vlf.draw of a textured floor (per-texel albedo, issue 6): the Cornell box with a checker
  # base-colour texture on its floor against the untextured .glb above, drawn into the host's
  # frame (scripts/tests/vlf_draw_textured.js), and that frame against `vlf render` of the .vlf.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gltf_textured)
  add_test(NAME vlf.gltf_textured_scene
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/obj_to_gltf.py
                   ${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj
                   ${CMAKE_CURRENT_BINARY_DIR}/gltf_textured/cornell_checker.glb
                   --albedo-texture floor=checker:4)
  set_tests_properties(vlf.gltf_textured_scene PROPERTIES LABELS "unit" TIMEOUT 30
                       FIXTURES_SETUP vlf_gltf_textured_scene)
  add_test(NAME js.vlf_draw_textured
           COMMAND glcave-host ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_draw_textured.js
                   --headless --size 128x128 --strict
                   --dump ${CMAKE_CURRENT_BINARY_DIR}/gltf_textured/vlf_draw_textured_dump
                   --set scene=${CMAKE_CURRENT_BINARY_DIR}/gltf_textured/cornell_checker.glb
                   --set plain=${CMAKE_CURRENT_BINARY_DIR}/gltf_plugin/cornell.glb
                   --set out=${CMAKE_CURRENT_BINARY_DIR}/gltf_textured)
  set_tests_properties(js.vlf_draw_textured PROPERTIES LABELS "gl" TIMEOUT 60
                       FIXTURES_REQUIRED "vlf_gltf_textured_scene;vlf_gltf_scene"
                       FIXTURES_SETUP vlf_draw_textured)
  add_test(NAME vlf.draw_textured_matches_render
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/tests/vlf_draw_compare.sh $<TARGET_FILE:vlf>
                   $<TARGET_FILE:glcave-compare> ${CMAKE_CURRENT_BINARY_DIR}/gltf_textured
                   cb_tex_draw vlf_draw_textured_dump)
  set_tests_properties(vlf.draw_textured_matches_render PROPERTIES LABELS "gl" TIMEOUT 60
                       FIXTURES_REQUIRED vlf_draw_textured)
endif()
