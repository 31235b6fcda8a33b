// RGBA8 images and PNG files: frame dumps of the slave (readFrame) and the master, and the
// inputs of glcave-compare. PNG goes through stb (stb_image / stb_image_write, Debian
// libstb-dev): header-only, compiled here with static linkage so common/ gains no link
// dependency and cannot clash with another copy of stb; DESIGN.md lists stb for common/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace glcave {

// An RGBA8 image, rows top to bottom, 4 bytes per pixel, no row padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;
};

// Writes `image` as an 8-bit RGBA PNG, atomically (a temporary file renamed over `path`). Returns
// false with a one-line *error naming the file.
bool writePng(const std::string& path, const Image& image, std::string* error);

// Reads a PNG (any bit depth or colour type stb understands; 16-bit channels are reduced to
// 8) as RGBA8. Returns false with a one-line *error naming the file and what is wrong.
bool readPng(const std::string& path, Image* image, std::string* error);

}  // namespace glcave
