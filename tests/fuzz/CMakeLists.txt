# libFuzzer targets (see tests/README.md): with GLCAVE_FUZZ=ON (clang), every fuzz_*.cpp here
# builds into an executable of the same name. Seed corpora: corpus/<target without fuzz_>/.
# Run one for 30 s: build-fuzz/tests/fuzz/fuzz_noglp -max_total_time=30 tests/fuzz/corpus/noglp
if(GLCAVE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GLCAVE_FUZZ needs clang: -DCMAKE_C_COMPILER=clang-14 "
                        "-DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
  # `fuzzers` builds just these (scripts/setup.sh builds only it in build-fuzz/).
  add_custom_target(fuzzers)
  foreach(_src ${_fuzzers})
    get_filename_component(_name ${_src} NAME_WE)
    add_executable(${_name} ${_src})
    add_dependencies(fuzzers ${_name})
    target_link_libraries(${_name} PRIVATE glcave_protocol)
    target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # The GL command stream decoder: the replay library, with no-op GL (glstream_noop.c).
  target_sources(fuzz_glstream PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/glstream_noop.c)
  target_link_libraries(fuzz_glstream PRIVATE glcave_replay)
  target_link_libraries(fuzz_journal PRIVATE glcave_journal)
endif()

# Writes the glstream seed corpus from a .glcs recording plus hand-made records (usage in
# glstream_seeds.cpp). Not a test; built in every configuration so it keeps compiling.
add_executable(glstream_seeds glstream_seeds.cpp)
target_link_libraries(glstream_seeds PRIVATE glcave_glcs glcave_glmodel glcave_protocol)
