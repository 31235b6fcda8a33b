// Irradiance texels: each triangle is split into T^2 equal-area sub-triangles (T per triangle,
// from its area and a target texel edge). A texel has two sides (0 = front, 1 = back); an
// "element" is (texel, side) = 2 * texel + side.
#pragma once

#include <cstdint>
#include <vector>

#include "vlfplugin/scene.h"

namespace glcave::vlf {

struct TexelLayout {
  std::vector<uint32_t> res;     // T per triangle
  std::vector<uint32_t> offset;  // first texel of each triangle
  std::vector<float> texelArea;  // per triangle: area / T^2
  uint32_t count = 0;
  float edge = 0.0f;  // target texel edge it was made for

  // specularEdge > 0: the texel edge for triangles of non-diffuse (specular) materials, whose
  // texels hold a radiance per direction and need more rays per texel and direction.
  static TexelLayout make(const Scene& scene, float texelEdge, uint32_t maxRes = 256,
                          float specularEdge = 0.0f);
  // Texel of the point with barycentric weights (1-b1-b2, b1, b2) on triangle tri.
  uint32_t texelOf(uint32_t tri, float b1, float b2) const;
  float areaOfTexel(uint32_t texel) const;
  uint32_t triangleOfTexel(uint32_t texel) const;
};

// Local sub-triangle index in a triangle of resolution T for grid cell (i, j): the T(T+1)/2 lower
// cells first (row j has T - j), then the T(T-1)/2 upper ones (row j has T - 1 - j).
uint32_t subTriangleIndex(uint32_t T, uint32_t i, uint32_t j, bool upper);
// Corners in (b1, b2) of that sub-triangle.
void subTriangleCorners(uint32_t T, uint32_t i, uint32_t j, bool upper, glm::dvec2 c[3]);

// Emitted radiance of every texel's front side (3 per texel): the mean of the triangle's
// emission over the texel's sub-triangle (Scene::meanEmission: exact for a textured emitter's
// filtered texture; Ke itself for an untextured one), so sum over texels of
// pi Le A equals the emitters' texture-integrated power.
std::vector<float> texelEmission(const Scene& scene, const TexelLayout& layout);
// Diffuse albedo of every texel (3 per texel, both sides): the mean of the triangle's albedo over
// the texel's sub-triangle (Scene::meanAlbedo: kd x the albedo texture's exact mean over the
// texel's UV footprint; kd itself without a texture).
std::vector<float> texelAlbedo(const Scene& scene, const TexelLayout& layout);
// Specular reflectance of every texel (3 per texel, both sides): Scene::meanSpecular over the
// texel's sub-triangle (ksFactor x the specular texture's exact footprint mean; ks itself without
// a texture).
std::vector<float> texelSpecular(const Scene& scene, const TexelLayout& layout);

}  // namespace glcave::vlf
