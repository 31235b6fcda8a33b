# The operator's console (docs/console.md): HTTP server, status receiver, page. The page's
# files (page/) are embedded into the library at build time by embed.cmake.
file(GLOB _page CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
set(_assets ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cpp)
add_custom_command(OUTPUT ${_assets}
                   COMMAND ${CMAKE_COMMAND} -DPAGE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/page
                           -DOUT=${_assets} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
                   DEPENDS ${_page} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
                   COMMENT "Embedding the console page")
find_package(nlohmann_json 3 REQUIRED)
add_library(glcave_console STATIC http_request.cpp http_server.cpp console_state.cpp stream_monitor.cpp console.cpp control_desk.cpp
                                  console_cmd.cpp
                                  ${_assets})
target_include_directories(glcave_console PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glcave_console PUBLIC glcave_common glcave_protocol nlohmann_json::nlohmann_json
                                     Threads::Threads)

add_executable(glcave_console_test http_request_test.cpp http_server_test.cpp console_state_test.cpp
                                   stream_monitor_test.cpp console_test.cpp
                                   control_desk_test.cpp)
target_link_libraries(glcave_console_test PRIVATE glcave_console GTest::gtest GTest::gtest_main)
gtest_discover_tests(glcave_console_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
