#include "avatar/texture_io.h"

#include <cstring>

// stb's implementation, private to this file (static functions).
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_JPEG
#define STBI_ONLY_PNG
#define STBI_ONLY_TGA
#define STBI_ONLY_BMP
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace glcave::avatar {

bool loadTexture(const std::string& path, TextureImage* out, std::string* error) {
  int w = 0, h = 0, channels = 0;
  stbi_set_flip_vertically_on_load(1);
  stbi_uc* pixels = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (!pixels) {
    *error = path + ": cannot decode the texture (" + stbi_failure_reason() + ")";
    return false;
  }
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
    stbi_image_free(pixels);
    *error =
        path + ": texture size " + std::to_string(w) + "x" + std::to_string(h) + " out of range";
    return false;
  }
  out->width = w;
  out->height = h;
  out->rgba.assign(pixels, pixels + static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  stbi_image_free(pixels);
  return true;
}

}  // namespace glcave::avatar
