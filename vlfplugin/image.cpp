#include "vlfplugin/image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include <glm/gtc/matrix_transform.hpp>

#include "common/image_io.h"

namespace glcave::vlf {

bool writePfm(const std::string& path, const RgbImage& im, std::string* error) {
  std::ofstream out(path, std::ios::binary);
  out << "PF\n" << im.width << " " << im.height << "\n-1.0\n";
  for (int y = im.height - 1; y >= 0; --y)  // PFM rows go bottom to top
    out.write(reinterpret_cast<const char*>(im.at(0, y)),
              static_cast<std::streamsize>(sizeof(float) * 3 * size_t(im.width)));
  if (!out) {
    if (error) *error = path + ": cannot write";
    return false;
  }
  return true;
}

std::optional<RgbImage> readPfm(const std::string& path, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<RgbImage> {
    if (error) *error = path + ": " + why;
    return std::nullopt;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open");
  std::string magic;
  int w = 0, h = 0;
  double scale = 0.0;
  in >> magic >> w >> h >> scale;
  if (!in || magic != "PF" || w <= 0 || h <= 0 || w > 65536 || h > 65536 || scale >= 0.0)
    return fail("not a little-endian RGB PFM");
  in.get();
  RgbImage im(w, h);
  for (int y = h - 1; y >= 0; --y)
    in.read(reinterpret_cast<char*>(im.at(0, y)),
            static_cast<std::streamsize>(sizeof(float) * 3 * size_t(w)));
  if (!in) return fail("truncated PFM");
  return im;
}

bool writeSrgbPng(const std::string& path, const RgbImage& im, std::string* error, float exposure) {
  Image out;
  out.width = im.width;
  out.height = im.height;
  out.rgba.resize(size_t(im.width) * size_t(im.height) * 4);
  for (size_t p = 0; p < size_t(im.width) * size_t(im.height); ++p) {
    for (int c = 0; c < 3; ++c) {
      const float v = std::clamp(im.rgb[3 * p + c] * exposure, 0.0f, 1.0f);
      const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
      out.rgba[4 * p + c] = static_cast<uint8_t>(std::lround(s * 255.0f));
    }
    out.rgba[4 * p + 3] = 255;
  }
  return writePng(path, out, error);
}

glm::dvec3 Camera::ray(double x, double y) const {
  const glm::dvec3 f = glm::normalize(target - eye);
  const glm::dvec3 r = glm::normalize(glm::cross(f, up));
  const glm::dvec3 u = glm::cross(r, f);
  const double t = std::tan(glm::radians(fovDegrees) / 2.0);
  const double aspect = double(width) / double(height);
  const double sx = (2.0 * x / width - 1.0) * t * aspect;
  const double sy = (1.0 - 2.0 * y / height) * t;
  return glm::normalize(f + sx * r + sy * u);
}

glm::mat4 Camera::viewProjection(double nearPlane, double farPlane) const {
  if (clipOverride) return glm::mat4(*clipOverride);
  const glm::dmat4 view = glm::lookAt(eye, target, up);
  const glm::dmat4 proj = glm::perspective(glm::radians(fovDegrees), double(width) / double(height),
                                           nearPlane, farPlane);
  return glm::mat4(proj * view);
}

ImageError compareImages(const RgbImage& a, const RgbImage& b, int x0, int y0, int w, int h) {
  ImageError e;
  if (a.width != b.width || a.height != b.height) return e;
  if (w <= 0 || h <= 0) x0 = 0, y0 = 0, w = a.width, h = a.height;
  double se = 0.0, rel = 0.0, sum = 0.0;
  size_t n = 0;
  for (int y = y0; y < std::min(a.height, y0 + h); ++y)
    for (int x = x0; x < std::min(a.width, x0 + w); ++x)
      for (int c = 0; c < 3; ++c) {
        const double va = a.at(x, y)[c], vb = b.at(x, y)[c], d = va - vb;
        se += d * d;
        rel += d * d / (vb * vb + 1e-2);
        e.maxError = std::max(e.maxError, std::abs(d));
        sum += vb;
        ++n;
      }
  if (n) {
    e.rmse = std::sqrt(se / double(n));
    e.relativeMse = rel / double(n);
    e.meanReference = sum / double(n);
  }
  return e;
}

}  // namespace glcave::vlf
