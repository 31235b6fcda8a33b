// Textures of the VLF scene from image files or bytes, decoded by stb_image through Debian's
// libtinygltf (tinygltf::LoadImageData), as the OBJ (map_Ke) and glTF loaders read them.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "vlfplugin/scene.h"

namespace glcave::vlf {

// Pixels as decoded (8 or 16 bits per channel, 1..4 channels; alpha ignored, grey replicated)
// into linear RGB: sRGB-decoded when srgb (glTF base-colour and emissive textures, MTL maps),
// else value / max. nullopt and a one-line *error (naming `name`) for anything else.
std::optional<Texture> textureFromPixels(const unsigned char* pixels, size_t bytes, int width,
                                         int height, int channels, int bits,
                                         const std::string& name, bool srgb, std::string* error);
// Decodes an encoded image (PNG, JPEG, ...) held in memory.
std::optional<Texture> decodeTexture(const unsigned char* data, size_t size,
                                     const std::string& name, bool srgb, std::string* error);
// Reads and decodes an image file; the error names the file ("cannot be read (missing?)",
// "cannot be decoded ...").
std::optional<Texture> readTextureFile(const std::string& file, bool srgb, std::string* error);

}  // namespace glcave::vlf
