# End-to-end tests (tier "e2e"): real GL programs under the shim, under a private Xvfb, with
# real slaves over loopback multicast. Skipped (77) where Xvfb cannot start.
add_test(NAME e2e.glxgears_record_replay
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/glxgears_record_replay.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-compare>)
set_tests_properties(e2e.glxgears_record_replay PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77)
# Chained batches in recordings: unchained, chained and a bad GLCAVE_CHAIN_FRAMES each replay
# to the master's frames.
add_test(NAME e2e.chain_frames
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/chain_frames.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-compare>)
set_tests_properties(e2e.chain_frames PROPERTIES LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
add_test(NAME e2e.glxgears_stream
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/glxgears_stream.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave>)
set_tests_properties(e2e.glxgears_stream PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_test(NAME e2e.cave_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cave_run.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-compare>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.cave_run PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_test(NAME e2e.swap_trace
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/swap_trace.sh $<TARGET_FILE:glcave>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.swap_trace PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_test(NAME e2e.es2gears_record_replay
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/es2gears_record_replay.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-compare>)
set_tests_properties(e2e.es2gears_record_replay PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77)
# The operator's console in headless Chromium (python3-selenium + chromium-driver).
add_test(NAME e2e.console_browser
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/console_browser.sh $<TARGET_FILE:glcave>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.console_browser PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# A master that restarts, followed by one --persist slave (issue 9).
add_test(NAME e2e.master_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/master_restart.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:cave_lines>)
set_tests_properties(e2e.master_restart PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# glmark2 killed mid-run and started again: three swap-locked --persist slaves follow (issue 9).
add_test(NAME e2e.master_restart_glmark2
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/master_restart_glmark2.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave>)
set_tests_properties(e2e.master_restart_glmark2 PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# glmark2's whole default benchmark (issue 3): per scene record -> replay, and one process
# streaming every scene to a headless slave. Short scenes at 160x120 keep them near a minute.
add_test(NAME e2e.glmark2_record_replay
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/glmark2_record_replay.sh $<TARGET_FILE:glcave> 20 0.25)
set_tests_properties(e2e.glmark2_record_replay PROPERTIES
                     LABELS "e2e" TIMEOUT 400 SKIP_RETURN_CODE 77)
# The state journal offline: replays that start late (glcave replay --from F) equal the master.
add_test(NAME e2e.journal_from
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/journal_from.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:gl_features> 0.3)
set_tests_properties(e2e.journal_from PROPERTIES LABELS "e2e" TIMEOUT 400 SKIP_RETURN_CODE 77)
# Late join: a slave started late and one killed and restarted twice, swap-locked with the
# master, replay pixel-exact from the frame each joins (the master's state journal).
add_test(NAME e2e.late_join
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> 0.8 6)
set_tests_properties(e2e.late_join PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# glcave run starts a dead wall's slave again; it joins late and replays like a reference.
add_test(NAME e2e.cave_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cave_restart.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-slave> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.cave_restart PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The journal's size over a run that keeps making and deleting objects: bounded.
add_test(NAME e2e.journal_size
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/journal_size.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:gl_features> 60000)
set_tests_properties(e2e.journal_size PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77)
# Late join into glmark2-es2's desktop scene: render targets read back on GLES.
add_test(NAME e2e.late_join_gles
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_gles.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave>)
set_tests_properties(e2e.late_join_gles PROPERTIES LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
# A wall stopped for 3 s comes back into the stream and the barrier of a master left alone.
add_test(NAME e2e.stall_rejoin
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stall_rejoin.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> 3)
set_tests_properties(e2e.stall_rejoin PROPERTIES
                     LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_test(NAME e2e.glmark2_stream
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/glmark2_stream.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> 0.15 0)
set_tests_properties(e2e.glmark2_stream PROPERTIES
                     LABELS "e2e" TIMEOUT 400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_test(NAME e2e.es2gears_stream
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/es2gears_stream.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave>)
set_tests_properties(e2e.es2gears_stream PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# glcave-host's scene on the CAVE, its camera told with glcaveCameraMatrices.
add_test(NAME e2e.host_cave
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host_cave.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_SOURCE_DIR}/scripts/scenes/cornell.js ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.host_cave PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# An orthographic host camera: different host frames, the same wall frames (the walls undo it).
add_test(NAME e2e.host_cave_ortho
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host_cave_ortho.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.host_cave_ortho PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The cheap master (GLCAVE_CHEAP=1, issue 3): the slave's frames equal a normal run's.
add_test(NAME e2e.cheap_master
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cheap_master.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:cave_lines>
                 $<TARGET_FILE:cave_lines_glsl>)
set_tests_properties(e2e.cheap_master PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The same with the VLF Cornell box drawn by the plugin in the host's frame (vlf.draw, a small bake).
add_test(NAME e2e.host_vlf_cave
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host_cave.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell.js ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json
                 --set obj=${CMAKE_SOURCE_DIR}/scripts/scenes/vlf_cornell_box.obj
                 --set out=${CMAKE_CURRENT_BINARY_DIR}/host_vlf_cave.vlf
                 --set directions=4 --set resolution=48 --set iterations=6)
set_tests_properties(e2e.host_vlf_cave PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The library scene (issue 8): scripts/scenes/library.js in glcave-host headless (VLF, avatar,
# physics plugins), checked from its frames: the character, its reflection, its shadow, the
# falling books; prints the per-pass frame times (docs/vlf-dynamic.md).
add_test(NAME e2e.library_scene
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/library_scene.py $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_CURRENT_BINARY_DIR}/library_scene 40)
set_tests_properties(e2e.library_scene PROPERTIES LABELS "gl" TIMEOUT 120)
# The same checks with the real skinned human (assimp-testmodels' BCN_Epileptic.X, docs/avatar.md).
add_test(NAME e2e.library_scene_bcn
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/library_scene.py $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_CURRENT_BINARY_DIR}/library_scene_bcn 40 character=bcn
                 character_file=/usr/share/assimp/models/X/BCN_Epileptic.X)
set_tests_properties(e2e.library_scene_bcn PROPERTIES LABELS "gl" TIMEOUT 120 SKIP_RETURN_CODE 77)

# The library scene's script API and its one-line errors (scripts/scenes/library_api_test.js).
add_test(NAME js.library_api
         COMMAND glcave-host ${CMAKE_SOURCE_DIR}/scripts/scenes/library_api_test.js --headless
                 --strict --size 128x128 --frames 2 --plugin-path ${CMAKE_BINARY_DIR}/tests/plugins
                 --set dir=${CMAKE_SOURCE_DIR}/scripts/scenes --set out=${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(js.library_api PROPERTIES LABELS "gl" TIMEOUT 60)

# The library scene through glcave run on the 4-wall cube (side-by-side stereo) and a reference
# wall whose eyes are compared with desktop renders from the same cameras.
add_test(NAME e2e.library_cave
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/library_cave.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.library_cave PROPERTIES LABELS "e2e" TIMEOUT 180 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The library scene streamed to the 4-wall cube in stereo at three head poses of the recorded
# path, every wall's eye against glcave-host --wall-view drawing it directly (docs/vlf-dynamic.md).
add_test(NAME e2e.library_walls_ref
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/library_walls_ref.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.library_walls_ref PROPERTIES LABELS "e2e" TIMEOUT 240 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The same with the real skinned human (BCN_Epileptic.X, character=bcn) at one head pose (the
# unturned one): its skinned mesh, volume lighting, shadow and mirror image on every wall's eye.
add_test(NAME e2e.library_walls_bcn
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/library_walls_ref.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json --heads 1 --min-own 1000 character=bcn
                 character_file=/usr/share/assimp/models/X/BCN_Epileptic.X)
set_tests_properties(e2e.library_walls_bcn PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The same with a curved mirror: a mirror ball added to the library (the VLF plugin's cube-map
# pass on the walls), the character seen in it on head 1's front wall.
add_test(NAME e2e.library_walls_curved
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/library_walls_ref.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json --heads 1 --ball -0.2,1.9,-0.9,0.3,10)
set_tests_properties(e2e.library_walls_curved PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# A wall larger than the master's frame (256 x 256 from 128 x 128) against direct renders of it
# at both sizes: the error of the master-sized offscreen passes, measured and bounded.
add_test(NAME e2e.library_wall_large
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/library_wall_large.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                 ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.library_wall_large PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The same wall joining the running session late (the master's journal brings the screen-sized
# images with their read-back pixels at the master's size): as close to the wall-sized render.
add_test(NAME e2e.library_wall_late
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/library_wall_late.sh $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-slave>
                 $<TARGET_FILE:glcave-host> ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.library_wall_late PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# A screen-sized image drawn once (tests/apps/screen_once) on a late wall larger than the
# master's frame: the journal's read-back resampled onto it, against the early wall's frames.
add_test(NAME e2e.screen_late
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/screen_late.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:screen_once>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.screen_late PROPERTIES LABELS "e2e" TIMEOUT 60 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# Viewport arrays and per-index scissor tests (tests/apps/viewport_array) streamed from a
# 128 x 128 master to a 512 x 256 side-by-side wall and a 256 x 256 mono one: each eye and the
# mono wall equal the program's own 256 x 256 render.
add_test(NAME e2e.viewport_array
         COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/viewport_array.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave_netdriver> $<TARGET_FILE:viewport_array>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.viewport_array PROPERTIES LABELS "e2e" TIMEOUT 60 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# A cluster's console (glcave console, not glcave run) pauses, recentres, switches stereo and
# restarts walls through Control datagrams on the stream's group.
add_test(NAME e2e.console_cluster_controls
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/console_cluster_controls.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:cave_lines> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.console_cluster_controls PROPERTIES
                     LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# The master's own status report (GLCAVE_STATUS_TO): its FDP sender's figures in its row.
add_test(NAME e2e.console_master_report
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/console_master_report.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:cave_lines> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.console_master_report PROPERTIES
                     LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# Late join with a cube map and a 2D array drawn into once: their pixels come from the journal.
add_test(NAME e2e.late_join_targets
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:gl_features>)
set_tests_properties(e2e.late_join_targets PROPERTIES LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
# Late join with renderbuffers (colour, depth, depth-stencil, multisampled), a multisample
# texture, a 3D texture, a cube-map array
# and a DSA texture's level 1 drawn into once and blitted every frame (issue 9).
add_test(NAME e2e.late_join_blit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:gl_features>
                 render-targets-blit 12 202 47200)
set_tests_properties(e2e.late_join_blit PROPERTIES LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
# The state journal's former gaps (issue 9): buffers deleted while a vertex array holds them,
# display-list calls crossing push/pop scopes; replays from later frames equal the master.
pkg_check_modules(JOURNAL_GAPS_GL IMPORTED_TARGET gl x11)
if(JOURNAL_GAPS_GL_FOUND)
  add_executable(journal_gaps journal_gaps.cpp)
  target_link_libraries(journal_gaps PRIVATE PkgConfig::JOURNAL_GAPS_GL)
  add_test(NAME e2e.journal_gaps
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/journal_gaps.sh $<TARGET_FILE:glcave>
                   $<TARGET_FILE:journal_gaps>)
  set_tests_properties(e2e.journal_gaps PROPERTIES LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  # A late slave gets integer and stencil render targets drawn once read back, and the
  # texture glCopyImageSubData copies one into (issue 9).
  add_test(NAME e2e.late_join_int_targets
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:journal_gaps>
                   int-targets 4 74 47400)
  set_tests_properties(e2e.late_join_int_targets PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  # ... and 1D, 1D-array, stencil-only and multisampled integer ones (issue 9).
  add_test(NAME e2e.late_join_more_targets
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:journal_gaps>
                   more-targets 8 74 47450)
  set_tests_properties(e2e.late_join_more_targets PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  # ... and textures copied from framebuffers (glCopyTexImage2D, glCopyTexSubImage2D,
  # glCopyImageSubData) and STENCIL_INDEX1/4/16 renderbuffers (issue 9).
  add_test(NAME e2e.late_join_copy_targets
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:journal_gaps>
                   copy-targets 13 72 47250)
  set_tests_properties(e2e.late_join_copy_targets PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
endif()
# GLES render targets that are not 2D RGBA8 textures (RG8, RGBA16F, R11F_G11F_B10F,
# depth-stencil textures, colour and depth-stencil renderbuffers, cube maps, a depth 2D
# array, a mip level) read back for a late joiner (issue 9).
pkg_check_modules(JOURNAL_GAPS_GLES IMPORTED_TARGET egl glesv2 x11)
if(JOURNAL_GAPS_GLES_FOUND)
  add_executable(journal_gaps_gles journal_gaps_gles.cpp)
  target_link_libraries(journal_gaps_gles PRIVATE PkgConfig::JOURNAL_GAPS_GLES)
  add_test(NAME e2e.late_join_gles_targets
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:journal_gaps_gles>
                   gles-targets 12 72 47270)
  set_tests_properties(e2e.late_join_gles_targets PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  # ... RGB8 and RGB ones (read as RGBA, the alpha dropped) and multisampled colour and
  # depth-stencil renderbuffers (resolved, drawn into on the joiner) (issue 9).
  add_test(NAME e2e.late_join_gles_more_targets
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:journal_gaps_gles>
                   gles-more-targets 18 76 47230)
  set_tests_properties(e2e.late_join_gles_more_targets PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  # ... and on GLES 2 (Mesa told to be one) mip levels past 0 (GL_OES_fbo_render_mipmap) of
  # an RGB texture (issue 9).
  add_test(NAME e2e.late_join_gles2_mips
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/late_join_targets.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:journal_gaps_gles>
                   gles2-mips 2 77 47290)
  set_tests_properties(e2e.late_join_gles2_mips PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
endif()
# Occlusion queries and conditional rendering: the slaves run the streamed queries in their
# own view; with the master's view their frames equal the master's, from the start and after
# a late join (tests/e2e/cond_render.sh).
pkg_check_modules(COND_RENDER_GL IMPORTED_TARGET gl x11)
if(COND_RENDER_GL_FOUND)
  add_executable(cond_render cond_render.cpp)
  target_link_libraries(cond_render PRIVATE PkgConfig::COND_RENDER_GL)
  foreach(_mode stream late)
    add_test(NAME e2e.cond_render_${_mode}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cond_render.sh $<TARGET_FILE:glcave_netdriver>
                     $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:cond_render>
                     ${_mode})
    set_tests_properties(e2e.cond_render_${_mode} PROPERTIES
                         LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  endforeach()
endif()
# Names the slave maps by a target (glCopyImageSubData: textures or renderbuffers) and query
# results the slave writes into its own GL_QUERY_BUFFER (tests/e2e/copy_query.sh, programs
# in tests/apps).
foreach(_case copy_image:stream copy_image:late query_buffer:stream query_buffer:late)
  string(REPLACE ":" ";" _parts ${_case})
  list(GET _parts 0 _app)
  list(GET _parts 1 _mode)
  add_test(NAME e2e.${_app}_${_mode}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/copy_query.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:${_app}>
                   ${_mode})
  set_tests_properties(e2e.${_app}_${_mode} PROPERTIES LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
endforeach()
# Query-buffer results on a CAVE wall with its own (off-axis) view: the wall's own counts,
# against the program rendered with the wall's projection (tests/e2e/query_wall.sh); and what
# a cheap master's program reads back from its queries (tests/e2e/cheap_query.sh).
add_test(NAME e2e.query_buffer_wall
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_wall.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave> $<TARGET_FILE:query_buffer>)
add_test(NAME e2e.cheap_query
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cheap_query.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:query_buffer>)
set_tests_properties(e2e.query_buffer_wall e2e.cheap_query PROPERTIES
                     LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77)
# Queries beyond cond_render (issue 3): a GLES 2.0 program's EXT/NV query and conditional
# render spellings streamed over EGL, from the start and across a late join.
pkg_check_modules(QUERY_GLES IMPORTED_TARGET egl glesv2 x11)
if(QUERY_GLES_FOUND)
  add_executable(query_gles query_gles.cpp)
  target_link_libraries(query_gles PRIVATE PkgConfig::QUERY_GLES)
  add_test(NAME e2e.query_gles_stream
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_gles>
                   same-frame stream)
  add_test(NAME e2e.query_gles_late
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_gles>
                   prev-frame late 1)
  set_tests_properties(e2e.query_gles_stream e2e.query_gles_late PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
endif()
# ... queries and conditional renders compiled into display lists (stream, late join),
# occlusion queries per eye in a stereo wall (same-frame and previous-frame results), and
# transform feedback objects whose names differ on a late joiner, captured every frame
# (stream, late join) or once before the first frame (late join: the master counts and reads
# back what the capture left, docs/gl-stream.md "Transform feedback").
if(COND_RENDER_GL_FOUND)
  add_executable(query_cases query_cases.cpp)
  target_link_libraries(query_cases PRIVATE PkgConfig::COND_RENDER_GL)
  foreach(_join stream late)
    add_test(NAME e2e.query_dlist_${_join}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                     $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_cases>
                     dlist ${_join})
    set_tests_properties(e2e.query_dlist_${_join} PROPERTIES
                         LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  endforeach()
  # ... the lists' queries deleted and their names generated again before the join.
  add_test(NAME e2e.query_dlist_reuse_late
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_cases>
                   dlist-reuse late)
  set_tests_properties(e2e.query_dlist_reuse_late PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  foreach(_mode stereo stereo-prev)
    add_test(NAME e2e.query_${_mode}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_stereo.sh $<TARGET_FILE:glcave>
                     $<TARGET_FILE:query_cases> $<TARGET_FILE:stereo_check> ${_mode})
    set_tests_properties(e2e.query_${_mode} PROPERTIES
                         LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  endforeach()
  foreach(_join stream late)
    add_test(NAME e2e.query_tf_${_join}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                     $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_cases>
                     tf-every ${_join})
    set_tests_properties(e2e.query_tf_${_join} PROPERTIES
                         LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  endforeach()
  add_test(NAME e2e.query_tf_once_late
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_cases>
                   tf-once late)
  set_tests_properties(e2e.query_tf_once_late PROPERTIES
                       LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  # ... captured before the join with separate attributes, with skipped components, a next
  # buffer and doubles, and captures paused or running over every frame end (the joiner
  # begins them again at the cut).
  foreach(_case separate:late skip:stream skip:late paused:late running:late)
    string(REPLACE ":" ";" _parts ${_case})
    list(GET _parts 0 _tf)
    list(GET _parts 1 _join)
    add_test(NAME e2e.query_tf_${_tf}_${_join}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                     $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:query_cases>
                     tf-${_tf} ${_join})
    set_tests_properties(e2e.query_tf_${_tf}_${_join} PROPERTIES
                         LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  endforeach()
endif()
# Transform feedback captures in a GLES 3.0 program (no glGetBufferSubData, no
# glDrawTransformFeedback): captured once before the join through the default object, and
# paused over every frame end in an object of separate attributes.
pkg_check_modules(TF_GLES IMPORTED_TARGET egl glesv2 x11)
if(TF_GLES_FOUND)
  add_executable(tf_gles tf_gles.cpp)
  target_link_libraries(tf_gles PRIVATE PkgConfig::TF_GLES)
  foreach(_case once:late paused:stream paused:late)
    string(REPLACE ":" ";" _parts ${_case})
    list(GET _parts 0 _tf)
    list(GET _parts 1 _join)
    add_test(NAME e2e.tf_gles_${_tf}_${_join}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/query_cases.sh $<TARGET_FILE:glcave_netdriver>
                     $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:tf_gles>
                     ${_tf} ${_join})
    set_tests_properties(e2e.tf_gles_${_tf}_${_join} PROPERTIES
                         LABELS "e2e" TIMEOUT 200 SKIP_RETURN_CODE 77)
  endforeach()
endif()
# glcave run --window on a quad-buffer wall: a window slave per eye where the display has no
# stereo visual (Xvfb), one stereo window slave where it has (emulated), the same images.
add_test(NAME e2e.cave_run_quad
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cave_run_quad.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-compare> $<TARGET_FILE:cave_lines>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(e2e.cave_run_quad PROPERTIES LABELS "e2e" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
