# netdriver/: the LD_PRELOAD shim and the generated GL model (see README.md).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(GLCAVE_GL_XML /usr/share/khronos-api/gl.xml CACHE FILEPATH "Khronos gl.xml")
if(NOT EXISTS ${GLCAVE_GL_XML})
  message(FATAL_ERROR "glcave: ${GLCAVE_GL_XML} not found: install Debian's khronos-api or set GLCAVE_GL_XML")
endif()

# The generator writes into the build tree (never into git) and regenerates the coverage
# report in the source docs/.
set(GLCAVE_GEN_DIR ${CMAKE_BINARY_DIR}/gen/gl CACHE INTERNAL "")
file(MAKE_DIRECTORY ${GLCAVE_GEN_DIR})
set(_gen ${GLCAVE_GEN_DIR}/gl_model.h ${GLCAVE_GEN_DIR}/gl_model.cpp
         ${GLCAVE_GEN_DIR}/shim_wrappers.cpp ${GLCAVE_GEN_DIR}/shim_hooks.h
         ${GLCAVE_GEN_DIR}/replay_decode.cpp)
add_custom_command(
  OUTPUT ${_gen} ${CMAKE_SOURCE_DIR}/docs/gl-coverage.md
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen/glgen.py
          --registry ${GLCAVE_GL_XML} --semantics ${CMAKE_CURRENT_SOURCE_DIR}/gen/semantics.txt
          --out ${GLCAVE_GEN_DIR} --coverage ${CMAKE_SOURCE_DIR}/docs/gl-coverage.md
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen/glgen.py ${CMAKE_CURRENT_SOURCE_DIR}/gen/semantics.txt
          ${GLCAVE_GL_XML}
  COMMENT "glgen: GL model from gl.xml + semantics.txt"
  VERBATIM)
add_custom_target(glcave_glgen DEPENDS ${_gen})

# Command ids and metadata, shared by the shim and the replayer.
add_library(glcave_glmodel STATIC ${GLCAVE_GEN_DIR}/gl_model.cpp)
add_dependencies(glcave_glmodel glcave_glgen)
target_include_directories(glcave_glmodel PUBLIC ${GLCAVE_GEN_DIR} ${CMAKE_SOURCE_DIR})

# The state journal (journal.h): what a late or restarted slave needs to rebuild the state.
add_library(glcave_journal STATIC journal.cpp)
target_include_directories(glcave_journal PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_journal PUBLIC glcave_glmodel glcave_protocol)
add_executable(glcave_journal_test journal_test.cpp journal_worker_test.cpp journal_worker.cpp)
target_link_libraries(glcave_journal_test PRIVATE glcave_journal GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_journal_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# .glcs file reader/writer (the shim writes, glcave info/replay read).
add_library(glcave_glcs STATIC glcs_file.cpp)
target_include_directories(glcave_glcs PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_glcs PUBLIC glcave_protocol)
add_executable(glcave_glcs_test glcs_file_test.cpp)
target_link_libraries(glcave_glcs_test PRIVATE glcave_glcs GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_glcs_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

add_library(glcave_netdriver SHARED ${GLCAVE_GEN_DIR}/shim_wrappers.cpp recorder.cpp interpose.cpp
                                    glx_shim.cpp egl_shim.cpp client_arrays.cpp buffer_maps.cpp
                                    uniforms.cpp camera.cpp cheap_master.cpp journal_worker.cpp)
add_dependencies(glcave_netdriver glcave_glgen)
set_target_properties(glcave_netdriver PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(glcave_netdriver PRIVATE glcave_glmodel glcave_journal glcave_glcs glcave_protocol glcave_common ${CMAKE_DL_LIBS})
target_link_options(glcave_netdriver PRIVATE
                    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/netdriver.map)
# Every symbol resolved at link time, except in sanitizer builds: clang's static ASan runtime
# leaves its report functions to the executable that loads the shim.
if(NOT GLCAVE_SANITIZE AND NOT GLCAVE_FUZZ)
  target_link_options(glcave_netdriver PRIVATE -Wl,--no-undefined)
endif()
set_source_files_properties(${GLCAVE_GEN_DIR}/shim_wrappers.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter")

# Every GL 1.0-4.6 / GLES 2-3 command is classified; prints the counts.
add_test(NAME gl_coverage
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen/glgen.py
                 --registry ${GLCAVE_GL_XML} --semantics ${CMAKE_CURRENT_SOURCE_DIR}/gen/semantics.txt
                 --out ${CMAKE_CURRENT_BINARY_DIR} --coverage ${CMAKE_CURRENT_BINARY_DIR}/gl-coverage.md)
set_tests_properties(gl_coverage PROPERTIES LABELS "unit")

# The generator's rule checks (gen/glgen_rules_test.sh): bad `raster` rules fail the build.
add_test(NAME netdriver.glgen_raster_rules
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gen/glgen_rules_test.sh ${Python3_EXECUTABLE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/gen/glgen.py ${CMAKE_CURRENT_SOURCE_DIR}/gen/semantics.txt
                 ${GLCAVE_GL_XML})
set_tests_properties(netdriver.glgen_raster_rules PROPERTIES LABELS "unit")
