# tests/apps: small GL programs of the project's own, run under the shim by e2e tests.
pkg_check_modules(APPS_GL REQUIRED IMPORTED_TARGET gl x11)

# VirtualGL-style interposition check (docs/netdriver-interposition.md).
add_executable(interpose_check interpose_check.c)
target_link_libraries(interpose_check PRIVATE PkgConfig::APPS_GL ${CMAKE_DL_LIBS})
# A second interposer preloaded after the shim (dlsym(RTLD_NEXT) through the shim).
add_library(second_interposer MODULE second_interposer.c)
target_link_libraries(second_interposer PRIVATE PkgConfig::APPS_GL ${CMAKE_DL_LIBS})
add_test(NAME e2e.interposition
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interposition_test.sh
                 $<TARGET_FILE:glcave_netdriver> $<TARGET_FILE:interpose_check>
                 $<TARGET_FILE:second_interposer>)
set_tests_properties(e2e.interposition PROPERTIES LABELS "e2e" SKIP_RETURN_CODE 77 TIMEOUT 60)

# The CAVE seam test: cave_lines on four walls, seam_check measures where its lines meet.
add_executable(cave_lines cave_lines.c)
target_link_libraries(cave_lines PRIVATE PkgConfig::APPS_GL m)
add_executable(cave_lines_glsl cave_lines_glsl.c)
target_link_libraries(cave_lines_glsl PRIVATE PkgConfig::APPS_GL m)
add_executable(seam_check seam_check.cpp)
target_link_libraries(seam_check PRIVATE glcave_common)
add_test(NAME e2e.cave_seams
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/cave_seams.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:cave_lines> $<TARGET_FILE:seam_check>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json $<TARGET_FILE:glcave-compare>)
set_tests_properties(e2e.cave_seams PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Stereo inside one slave (side-by-side, top-bottom, anaglyph) against a slave per eye.
add_executable(stereo_check stereo_check.cpp)
target_link_libraries(stereo_check PRIVATE glcave_common)
add_test(NAME e2e.cave_stereo
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/cave_stereo.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:cave_lines> $<TARGET_FILE:stereo_check>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json $<TARGET_FILE:glcave-compare>)
set_tests_properties(e2e.cave_stereo PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The operator's stereo switch at one frame on every wall, without restarting the slaves.
add_test(NAME e2e.stereo_switch
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/stereo_switch.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:cave_lines> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.stereo_switch PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Shader programs' cameras on the walls (projection uniform, combined MVP).
add_test(NAME e2e.cave_shader_seams
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/cave_shader_seams.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:cave_lines> $<TARGET_FILE:cave_lines_glsl> $<TARGET_FILE:seam_check>
                 $<TARGET_FILE:stereo_check> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.cave_shader_seams PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The GLFW window back end against the headless one.
add_test(NAME e2e.window_backend
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/window_backend.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:cave_lines> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.window_backend PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Quad-buffer stereo in one window slave (an FBO standing in for the stereo buffers) against
# the separate eye images of the same stream, and the fallback on Xvfb's mono window;
# window_buffers names its window's buffers (GL_BACK, GL_NONE, GL_BACK_RIGHT, GL_BACK_LEFT).
add_executable(window_buffers window_buffers.cpp)
target_link_libraries(window_buffers PRIVATE PkgConfig::APPS_GL)
add_test(NAME e2e.quad_buffer
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/quad_buffer.sh $<TARGET_FILE:glcave-slave>
                 $<TARGET_FILE:glcave_netdriver> $<TARGET_FILE:cave_lines>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json $<TARGET_FILE:glcave-compare>
                 $<TARGET_FILE:gl_features> $<TARGET_FILE:window_buffers>)
set_tests_properties(e2e.quad_buffer PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77)

# Feature programs (gl_features MODE): each recorded under the shim, replayed headless and
# compared with the master's frames pixel for pixel (tests/e2e/gl_features.sh).
add_executable(gl_features gl_features.cpp)
target_link_libraries(gl_features PRIVATE PkgConfig::APPS_GL)
foreach(mode client-arrays restart map-range persistent ubo instancing pbo-unpack tex-array dsa
             readpixels fixed-arrays shared-contexts multidraw multidraw-elements
             indirect-count indirect-client-arrays render-targets indirect-client-commands)
  add_test(NAME e2e.gl_features.${mode}
           COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/gl_features.sh $<TARGET_FILE:glcave>
                   $<TARGET_FILE:gl_features> ${mode})
  set_tests_properties(e2e.gl_features.${mode} PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach()
# Several GL threads recording at once (two workers with their own contexts, moving between
# threads every frame, the main thread composing): record -> replay pixel-exact, and the same
# streamed to a slave that joins late through the state journal (tests/e2e/gl_threads.sh).
find_package(Threads REQUIRED)
add_executable(gl_threads gl_threads.cpp)
target_link_libraries(gl_threads PRIVATE PkgConfig::APPS_GL Threads::Threads)
add_test(NAME e2e.gl_threads
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/gl_threads.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:gl_threads>)
set_tests_properties(e2e.gl_threads PROPERTIES LABELS "e2e" TIMEOUT 180 SKIP_RETURN_CODE 77)
add_test(NAME e2e.gl_threads_stream
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/gl_threads_stream.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:gl_threads>)
set_tests_properties(e2e.gl_threads_stream PROPERTIES
                     LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# Contexts made and destroyed one after another (as glmark2's scenes) while streaming: the
# master's RSS per context stays bounded (tests/e2e/ctx_churn_rss.sh, docs/reliability.md).
add_executable(ctx_churn ctx_churn.cpp)
target_link_libraries(ctx_churn PRIVATE PkgConfig::APPS_GL)
add_test(NAME e2e.ctx_churn_rss
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/ctx_churn_rss.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:ctx_churn>)
set_tests_properties(e2e.ctx_churn_rss PROPERTIES LABELS "e2e" TIMEOUT 150 SKIP_RETURN_CODE 77)
# What the stream cannot carry (commands of an *IndirectCount draw in client memory) is said once.
add_test(NAME e2e.gl_features.unstreamed-notice
         COMMAND ${CMAKE_SOURCE_DIR}/tests/apps/gl_features_unstreamed.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:gl_features>)
set_tests_properties(e2e.gl_features.unstreamed-notice PROPERTIES LABELS "e2e" TIMEOUT 120
                     SKIP_RETURN_CODE 77)

# The same check through EGL + GLES 2 (client arrays are legal there too).
pkg_check_modules(APPS_GLES2 IMPORTED_TARGET egl glesv2)
if(APPS_GLES2_FOUND)
  add_executable(gles2_client_arrays gles2_client_arrays.cpp)
  target_link_libraries(gles2_client_arrays PRIVATE PkgConfig::APPS_GLES2 PkgConfig::APPS_GL)
  add_test(NAME e2e.gl_features.gles2-client-arrays
           COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/gl_features.sh $<TARGET_FILE:glcave>
                   $<TARGET_FILE:gles2_client_arrays> client-arrays)
  set_tests_properties(e2e.gl_features.gles2-client-arrays PROPERTIES LABELS "e2e" TIMEOUT 120
                       SKIP_RETURN_CODE 77)
  # GLES 3.1 indirect draws from buffers, and one over client memory that GLES refuses.
  add_executable(gles31_indirect gles31_indirect.cpp)
  target_link_libraries(gles31_indirect PRIVATE PkgConfig::APPS_GLES2 PkgConfig::APPS_GL)
  add_test(NAME e2e.gl_features.gles31-indirect
           COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/gl_features.sh $<TARGET_FILE:glcave>
                   $<TARGET_FILE:gles31_indirect> indirect)
  set_tests_properties(e2e.gl_features.gles31-indirect PROPERTIES LABELS "e2e" TIMEOUT 120
                       SKIP_RETURN_CODE 77)
  # viewport_array through EGL + GLES 3.2 (OES_viewport_array's calls, glEnableiOES), on the
  # walls of e2e.viewport_array (tests/e2e/viewport_array.sh).
  add_executable(viewport_array_gles viewport_array.cpp)
  target_compile_definitions(viewport_array_gles PRIVATE VIEWPORT_ARRAY_GLES)
  target_link_libraries(viewport_array_gles PRIVATE PkgConfig::APPS_GLES2 PkgConfig::APPS_GL)
  add_test(NAME e2e.viewport_array_gles
           COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/viewport_array.sh $<TARGET_FILE:glcave>
                   $<TARGET_FILE:glcave_netdriver> $<TARGET_FILE:viewport_array_gles>
                   ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
  set_tests_properties(e2e.viewport_array_gles PROPERTIES LABELS "e2e" TIMEOUT 60
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()

# The VLF plugin's drawing on a side-by-side stereo wall.
add_test(NAME e2e.vlf_stereo
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/vlf_stereo.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 $<TARGET_FILE:stereo_check> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json ${CMAKE_SOURCE_DIR})
set_tests_properties(e2e.vlf_stereo PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Render targets drawn in frame 1 only and blitted every frame (renderbuffers, a 3D texture,
# a cube-map array, a DSA level): the replay from frame 1 equals the master's
# (e2e.late_join_blit joins the same program late).
add_test(NAME e2e.gl_features.render-targets-blit
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/gl_features.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:gl_features> render-targets-blit)
set_tests_properties(e2e.gl_features.render-targets-blit PROPERTIES LABELS "e2e" TIMEOUT 120
                     SKIP_RETURN_CODE 77)

# glCopyImageSubData with the slave's names (copy_image) and query results written into a
# GL_QUERY_BUFFER and drawn with (query_buffer), streamed to a slave by tests/e2e/copy_query.sh.
add_executable(copy_image copy_image.cpp)
target_link_libraries(copy_image PRIVATE PkgConfig::APPS_GL)
add_executable(query_buffer query_buffer.cpp)
target_link_libraries(query_buffer PRIVATE PkgConfig::APPS_GL)

# A window-sized offscreen image drawn once and shown every frame (screen_once), on a wall
# larger than the master's frame that joins late (tests/e2e/screen_late.sh): the late wall's
# image comes from the journal's read-back, resampled onto the wall's size.
add_executable(screen_once screen_once.cpp)
target_link_libraries(screen_once PRIVATE PkgConfig::APPS_GL)
# Viewport arrays and per-index scissor tests (GL 4.1) into a window-sized framebuffer object
# and onto the window, on walls of another size (tests/e2e/viewport_array.sh).
add_executable(viewport_array viewport_array.cpp)
target_link_libraries(viewport_array PRIVATE PkgConfig::APPS_GL)
