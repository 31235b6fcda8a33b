# Plugins for the scripting host's tests: a working one, one built for another ABI, and a
# library that is no plugin at all. Output next to each other in build/tests/plugins.
foreach(_p testplugin badabi nosym)
  add_library(glcave_${_p} SHARED ${_p}.c)
  target_include_directories(glcave_${_p} PRIVATE ${CMAKE_SOURCE_DIR})
  set_target_properties(glcave_${_p} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
