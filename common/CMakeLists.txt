find_package(nlohmann_json 3 REQUIRED)
find_package(glm REQUIRED)
glcave_library(glcave_common ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET glcave_common)
  target_link_libraries(glcave_common PUBLIC glcave_protocol nlohmann_json::nlohmann_json glm::glm
                                      ${CMAKE_DL_LIBS})
  target_compile_definitions(glcave_common_test PRIVATE GLCAVE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
