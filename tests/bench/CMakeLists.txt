# Benchmarks (see tests/README.md): never CTest tests; they print numbers for docs.
add_executable(bench_codec codec_bench.cpp)
target_link_libraries(bench_codec PRIVATE glcave_common glcave_protocol)
# LZO1X-1 (the XVR Network Renderer's codec) only as a point of comparison.
pkg_check_modules(LZO2 IMPORTED_TARGET lzo2)
if(LZO2_FOUND)
  target_link_libraries(bench_codec PRIVATE PkgConfig::LZO2)
  target_compile_definitions(bench_codec PRIVATE GLCAVE_HAVE_LZO)
else()
  find_library(LZO2_LIBRARY lzo2)
  if(LZO2_LIBRARY)
    target_link_libraries(bench_codec PRIVATE ${LZO2_LIBRARY})
    target_compile_definitions(bench_codec PRIVATE GLCAVE_HAVE_LZO)
  else()
    message(STATUS "bench_codec: liblzo2 not found, LZO1X-1 left out of the comparison")
  endif()
endif()

# --- transport benchmark (tests/bench/run_transport_bench.sh); never a CTest test ---
add_executable(tcp_bench tcp_bench.cpp)
target_include_directories(tcp_bench PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(tcp_bench PRIVATE glcave_protocol PkgConfig::SODIUM)

add_executable(fdp_bench fdp_bench.cpp)
target_link_libraries(fdp_bench PRIVATE glcave_protocol PkgConfig::SODIUM)

find_path(NORM_INCLUDE_DIR normApi.h)
find_library(NORM_LIBRARY norm)
if(NORM_INCLUDE_DIR AND NORM_LIBRARY)
  add_executable(norm_bench norm_bench.cpp)
  target_include_directories(norm_bench PRIVATE ${CMAKE_SOURCE_DIR} ${NORM_INCLUDE_DIR})
  target_link_libraries(norm_bench PRIVATE glcave_protocol ${NORM_LIBRARY} PkgConfig::SODIUM Threads::Threads)
else()
  message(STATUS "libnorm not found (Debian: libnorm-dev): norm_bench not built")
endif()

# --- the shim's encoder throughput (tests/bench/shim_bench.sh runs it under the shim) ---
add_executable(bench_encoder encoder_bench.cpp)
target_link_libraries(bench_encoder PRIVATE ${CMAKE_DL_LIBS})

# --- the state journal's cost per frame on the master (bench_journal FILE.glcs) ---
add_executable(bench_journal journal_bench.cpp)
target_link_libraries(bench_journal PRIVATE glcave_journal glcave_glcs)

# --- the run-control file's per-frame cost in the shim (bench_run_control [N] [RUNS]) ---
add_executable(bench_run_control run_control_bench.cpp)
target_link_libraries(bench_run_control PRIVATE glcave_common)

# CRC32C implementations side by side (numbers in docs/performance.md, issue 2).
add_executable(bench_crc crc_bench.cpp)
target_link_libraries(bench_crc PRIVATE glcave_protocol)

# --- the batch pre-filters' gain and speed on a recording (bench_filter FILE.glcs) ---
add_executable(bench_filter filter_bench.cpp)
target_link_libraries(bench_filter PRIVATE glcave_glcs glcave_glmodel glcave_protocol)

# --- FDP goodput under loss on the simulated network (deterministic; docs/performance.md) ---
add_executable(fdp_sim_bench fdp_sim_bench.cpp)
target_include_directories(fdp_sim_bench PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(fdp_sim_bench PRIVATE glcave_protocol PkgConfig::SODIUM)
