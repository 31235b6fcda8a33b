find_package(nlohmann_json 3 REQUIRED)
glcave_library(glcave_common ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(glcave_common PUBLIC glcave_protocol nlohmann_json::nlohmann_json)
