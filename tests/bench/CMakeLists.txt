# see tests/README.md

# --- transport benchmark (tests/bench/run_transport_bench.sh); never a CTest test ---
add_executable(tcp_bench tcp_bench.cpp)
target_include_directories(tcp_bench PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(tcp_bench PRIVATE PkgConfig::SODIUM)

add_executable(fdp_bench fdp_bench.cpp)
target_link_libraries(fdp_bench PRIVATE glcave_protocol PkgConfig::SODIUM)

find_path(NORM_INCLUDE_DIR normApi.h)
find_library(NORM_LIBRARY norm)
if(NORM_INCLUDE_DIR AND NORM_LIBRARY)
  add_executable(norm_bench norm_bench.cpp)
  target_include_directories(norm_bench PRIVATE ${CMAKE_SOURCE_DIR} ${NORM_INCLUDE_DIR})
  target_link_libraries(norm_bench PRIVATE ${NORM_LIBRARY} PkgConfig::SODIUM Threads::Threads)
else()
  message(STATUS "libnorm not found (Debian: libnorm-dev): norm_bench not built")
endif()
