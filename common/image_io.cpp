#include "common/image_io.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

// stb's implementation, private to this file (static functions), from a system header so
// its own warnings stay out of the build.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "common/atomic_file.h"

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
  // Encoded in memory, then written whole (common/atomic_file.h).
  std::string png;
  auto append = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(append, &png, image.width, image.height, 4, image.rgba.data(),
                              image.width * 4)) {
    *error = path + ": cannot encode the PNG";
    return false;
  }
  return writeFileAtomically(path, png, error);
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
