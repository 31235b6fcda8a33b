cmake_minimum_required(VERSION 3.25)
project(glcave VERSION 0.1.0 LANGUAGES C CXX)

# glcave: OpenGL programs on a CAVE. See ../shared/DESIGN.md and docs/architecture.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(GLCAVE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GLCAVE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror=return-type)
if(GLCAVE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GLCAVE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(GTest REQUIRED)

enable_testing()
include(GoogleTest)

# A library's unit tests sit beside its sources as *_test.cpp and build into one
# GoogleTest binary per library; everything else in the folder builds the library.
function(glcave_library name dir)
  file(GLOB _all CONFIGURE_DEPENDS ${dir}/*.cpp)
  file(GLOB _tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  set(_srcs ${_all})
  if(_tests)
    list(REMOVE_ITEM _srcs ${_tests})
  endif()
  if(NOT _srcs)
    return()  # folder not populated yet
  endif()
  add_library(${name} STATIC ${_srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  if(_tests)
    add_executable(${name}_test ${_tests})
    target_link_libraries(${name}_test PRIVATE ${name} GTest::gtest GTest::gtest_main)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(protocol)
add_subdirectory(netdriver)
add_subdirectory(slave)
add_subdirectory(scripts)
add_subdirectory(tools)
add_subdirectory(tests)
add_subdirectory(vlfplugin)
