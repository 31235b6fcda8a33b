# physics/: rigid bodies (Bullet from Debian) for scripted scenes: glcave_physics (a small wrapper:
# boxes, static or dynamic, stepped at a fixed rate), its unit tests, and the glcave-host plugin
# libglcave_physics.so (LoadPlugin("physics"); docs/scripting.md "Rigid bodies").
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(glm REQUIRED)

add_library(glcave_physics STATIC rigid_world.cpp)
target_include_directories(glcave_physics PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_physics PUBLIC PkgConfig::BULLET glm::glm)
set_target_properties(glcave_physics PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Bullet's headers are not clean under the project's warnings: they are system headers here.
get_target_property(_bullet_inc PkgConfig::BULLET INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(glcave_physics SYSTEM PUBLIC ${_bullet_inc})

add_executable(glcave_physics_test rigid_world_test.cpp)
target_link_libraries(glcave_physics_test PRIVATE glcave_physics GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_physics_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

add_library(glcave_physics_plugin SHARED plugin/physics_plugin.cpp)
target_link_libraries(glcave_physics_plugin PRIVATE glcave_physics)
set_target_properties(glcave_physics_plugin PROPERTIES OUTPUT_NAME glcave_physics
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/scripts)
