# avatar/: Cal3D characters with GPU skinning and IK (glcave_avatar), the glcave-host plugin
# libglcave_avatar.so, and two test binaries: glcave_avatar_test (unit: loading, math, IK, no
# GL) and glcave_avatar_gl_test (gl: the skinning shaders on headless EGL llvmpipe).
pkg_check_modules(CAL3D REQUIRED IMPORTED_TARGET cal3d)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)  # libassimp-dev: other skinned formats
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _srcs EXCLUDE REGEX "_test\\.cpp$")
add_library(glcave_avatar STATIC ${_srcs})
target_include_directories(glcave_avatar PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_avatar PUBLIC PkgConfig::CAL3D glm::glm TinyGLTF::TinyGLTF PkgConfig::ASSIMP)
if(GLCAVE_SANITIZE OR GLCAVE_FUZZ)
  # Debian's libcal3d exports no typeinfo for its classes, which UBSan's vptr check needs.
  target_compile_options(glcave_avatar PUBLIC -fno-sanitize=vptr)
endif()

set(_assets ${CMAKE_SOURCE_DIR}/../shared/assets)
# assimp-testmodels (Debian): the real skinned human of the assimp tests use (BCN_Epileptic.X)
set(_assimp_models /usr/share/assimp/models)
file(GLOB _unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER _unit EXCLUDE REGEX "_gl_test\\.cpp$")
add_executable(glcave_avatar_test ${_unit})
target_link_libraries(glcave_avatar_test PRIVATE glcave_avatar GTest::gtest GTest::gtest_main)
target_compile_definitions(glcave_avatar_test PRIVATE GLCAVE_ASSETS="${_assets}"
                                                     GLCAVE_ASSIMP_MODELS="${_assimp_models}")
set(_lsan "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
gtest_discover_tests(glcave_avatar_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" ENVIRONMENT
                     "${_lsan}")

file(GLOB _gl CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_gl_test.cpp)
if(_gl)
  add_executable(glcave_avatar_gl_test ${_gl})
  target_link_libraries(glcave_avatar_gl_test PRIVATE glcave_avatar glcave_display GTest::gtest
                                                      GTest::gtest_main)
  target_compile_definitions(glcave_avatar_gl_test PRIVATE GLCAVE_ASSETS="${_assets}"
                                                          GLCAVE_ASSIMP_MODELS="${_assimp_models}")
  gtest_discover_tests(glcave_avatar_gl_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "gl" ENVIRONMENT
                       "${_lsan}")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugin/avatar_plugin.cpp)
  add_library(glcave_avatar_plugin SHARED plugin/avatar_plugin.cpp)
  target_link_libraries(glcave_avatar_plugin PRIVATE glcave_avatar glcave_common)
  set_target_properties(glcave_avatar_plugin PROPERTIES OUTPUT_NAME glcave_avatar
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/plugins)
endif()

# Benchmark (never a test): skinning cost for 1, 10 and 50 characters; docs/performance.md.
add_executable(avatar_skinning_bench bench/skinning_bench.cpp)
target_link_libraries(avatar_skinning_bench PRIVATE glcave_avatar glcave_display)

# End-to-end (tier "e2e", registered here beside the code it measures, as tests/e2e does):
# the animated character through the shim to a slave, wire bytes per frame at ~1K and ~10K
# vertices and pixel-equal replay, LBS and DQS. Loopback ports 47100-47199, 239.255.71.x.
if(TARGET glcave_avatar_plugin AND TARGET glcave-slave AND TARGET glcave_netdriver)
  add_test(NAME e2e.avatar_stream
           COMMAND ${CMAKE_SOURCE_DIR}/tests/e2e/avatar_stream.sh $<TARGET_FILE:glcave_netdriver>
                   $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave> $<TARGET_FILE:glcave-host>
                   ${CMAKE_BINARY_DIR}/tests/plugins ${CMAKE_SOURCE_DIR}/scripts/scenes/avatar_cylinder.js)
  set_tests_properties(e2e.avatar_stream PROPERTIES LABELS "e2e" TIMEOUT 300 SKIP_RETURN_CODE 77
                                                    RUN_SERIAL TRUE)
endif()

# The plugin's assimp route from a script (the real human of assimp-testmodels; logs SKIPPED
# and passes where the package is not installed).
if(TARGET glcave_avatar_plugin)
  add_test(NAME js.avatar_assimp
           COMMAND glcave-host ${CMAKE_CURRENT_SOURCE_DIR}/plugin/assimp_load_test.js --headless
                   --frames 6 --strict --plugin-path ${CMAKE_BINARY_DIR}/tests/plugins
                   --set model=${_assimp_models}/X/BCN_Epileptic.X)
  set_tests_properties(js.avatar_assimp PROPERTIES LABELS "gl" TIMEOUT 60)
endif()
