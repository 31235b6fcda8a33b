#include "vlfplugin/texture_decode.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <vector>

#include <tiny_gltf.h>

namespace glcave::vlf {

std::optional<Texture> textureFromPixels(const unsigned char* pixels, size_t bytes, int width,
                                         int height, int channels, int bits,
                                         const std::string& name, bool srgb, std::string* error) {
  if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || (bits != 8 && bits != 16)) {
    if (error) *error = "image '" + name + "': unsupported pixel format";
    return std::nullopt;
  }
  const size_t bpc = size_t(bits / 8), nc = size_t(channels);
  const size_t n = size_t(width) * size_t(height);
  if (bytes < n * nc * bpc) {
    if (error) *error = "image '" + name + "': fewer pixels than its size says";
    return std::nullopt;
  }
  Texture t;
  t.name = name;
  t.width = width;
  t.height = height;
  t.rgb.resize(3 * n);
  const double maxValue = bits == 8 ? 255.0 : 65535.0;
  auto decode = [&](double c) {
    if (!srgb) return c;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < 3; ++k) {
      const size_t ch = nc <= 2 ? 0 : k;  // grey (+ alpha) replicated
      const unsigned char* p = pixels + (i * nc + ch) * bpc;
      const double v = bpc == 1 ? double(p[0]) : double(p[0] | (unsigned(p[1]) << 8));
      t.rgb[3 * i + k] = float(decode(v / maxValue));
    }
  return t;
}

std::optional<Texture> decodeTexture(const unsigned char* data, size_t size,
                                     const std::string& name, bool srgb, std::string* error) {
  if (size == 0 || size > size_t(1) << 31) {
    if (error) *error = "image '" + name + "': empty or too large";
    return std::nullopt;
  }
  tinygltf::Image image;
  std::string err, warn;
  if (!tinygltf::LoadImageData(&image, 0, &err, &warn, 0, 0, data, int(size), nullptr)) {
    if (error)
      *error =
          "image '" + name + "': cannot be decoded (not a PNG, JPEG, BMP or GIF stb_image reads)";
    return std::nullopt;
  }
  return textureFromPixels(image.image.data(), image.image.size(), image.width, image.height,
                           image.component, image.bits, name, srgb, error);
}

std::optional<Texture> readTextureFile(const std::string& file, bool srgb, std::string* error) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (error) *error = "image '" + file + "' cannot be read (missing?)";
    return std::nullopt;
  }
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  return decodeTexture(bytes.data(), bytes.size(), file, srgb, error);
}

}  // namespace glcave::vlf
