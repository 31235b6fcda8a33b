#include "common/image_io.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

#include <unistd.h>

// stb's implementation, private to this file (static functions), from a system header so
// its own warnings stay out of the build.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

namespace glcave {

bool writePng(const std::string& path, const Image& image, std::string* error) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != size_t(image.width) * size_t(image.height) * 4) {
    *error = path + ": cannot write a " + std::to_string(image.width) + "x" +
             std::to_string(image.height) + " image from " + std::to_string(image.rgba.size()) +
             " bytes of RGBA8";
    return false;
  }
  if (image.width > std::numeric_limits<int>::max() / 4) {
    *error = path + ": image too wide for PNG output";
    return false;
  }
  // Written beside and renamed over: a reader (or a process killed mid-write) never leaves a
  // half-written PNG under the final name.
  std::string tmp = path + ".part" + std::to_string(::getpid());
  if (!stbi_write_png(tmp.c_str(), image.width, image.height, 4, image.rgba.data(),
                      image.width * 4)) {
    *error = path + ": cannot write PNG (" + std::strerror(errno) + ")";
    std::remove(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": cannot write PNG (rename: " + std::strerror(errno) + ")";
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

bool readPng(const std::string& path, Image* image, std::string* error) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    *error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  int w = 0, h = 0, channels = 0;
  stbi_uc* pixels = stbi_load_from_file(f, &w, &h, &channels, 4);
  std::fclose(f);
  if (!pixels) {
    *error = path + ": not a readable PNG (" + stbi_failure_reason() + ")";
    return false;
  }
  image->width = w;
  image->height = h;
  image->rgba.assign(pixels, pixels + size_t(w) * size_t(h) * 4);
  stbi_image_free(pixels);
  return true;
}

}  // namespace glcave
