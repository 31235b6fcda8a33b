// Linear RGB float images of the VLF renderers and the reference: PFM (linear radiance) and
// sRGB PNG output, the pinhole camera they share, and the error measures of the trade-off.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace glcave::vlf {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // rows top to bottom, 3 floats per pixel
  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, 0.0f) {}
  float* at(int x, int y) { return rgb.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
  const float* at(int x, int y) const {
    return rgb.data() + (size_t(y) * size_t(width) + size_t(x)) * 3;
  }
};

bool writePfm(const std::string& path, const RgbImage& image, std::string* error);
std::optional<RgbImage> readPfm(const std::string& path, std::string* error);
// Clamped linear -> sRGB 8-bit PNG (exposure multiplies first).
bool writeSrgbPng(const std::string& path, const RgbImage& image, std::string* error,
                  float exposure = 1.0f);

// Pinhole camera: vertical field of view, pixel centres (x + 0.5, y + 0.5), y down the image.
struct Camera {
  glm::dvec3 eye{0, 1, 3.9}, target{0, 1, 0}, up{0, 1, 0};
  double fovDegrees = 40.0;
  int width = 256, height = 256;
  // When set, viewProjection returns this clip-from-world matrix instead of the pinhole's
  // (an off-axis CAVE wall's eye: glcave-host --wall-view); eye must then be its centre of
  // projection. ray() still follows the pinhole.
  std::optional<glm::dmat4> clipOverride;
  // Unit direction of the ray through pixel (x, y)'s centre.
  glm::dvec3 ray(double x, double y) const;
  // Right-handed view and perspective matrices (OpenGL clip space) for near/far.
  glm::mat4 viewProjection(double nearPlane, double farPlane) const;
};

struct ImageError {
  double rmse = 0.0;         // over pixels and channels, linear radiance
  double relativeMse = 0.0;  // mean of (a - b)^2 / (b^2 + 1e-2), channels averaged
  double maxError = 0.0;     // max |a - b| over the region
  double meanReference = 0.0;
};
// Error of `image` against `reference` over the region [x0, x0 + w) x [y0, y0 + h) (whole image
// when w or h is 0). Sizes must match.
ImageError compareImages(const RgbImage& image, const RgbImage& reference, int x0 = 0, int y0 = 0,
                         int w = 0, int h = 0);

}  // namespace glcave::vlf
