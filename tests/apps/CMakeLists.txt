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
