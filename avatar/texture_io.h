// Colour maps of characters: JPEG, PNG, TGA or BMP files decoded to RGBA8 (stb_image, Debian
// libstb-dev, compiled privately in texture_io.cpp as common/image_io.cpp does for PNG).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace glcave::avatar {

struct TextureImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // rows bottom to top, as glTexImage2D takes them
};

// False with one line in *error naming the file and stb's reason.
bool loadTexture(const std::string& path, TextureImage* out, std::string* error);

}  // namespace glcave::avatar
