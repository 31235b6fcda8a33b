glcave_library(glcave_protocol ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(glcave_protocol PUBLIC Threads::Threads PRIVATE ZLIB::ZLIB PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::SODIUM)
