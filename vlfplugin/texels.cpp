#include "vlfplugin/texels.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace glcave::vlf {

uint32_t subTriangleIndex(uint32_t T, uint32_t i, uint32_t j, bool upper) {
  if (!upper) return j * T - j * (j - 1) / 2 + i;
  return T * (T + 1) / 2 + j * (T - 1) - j * (j - 1) / 2 + i;
}

void subTriangleCorners(uint32_t T, uint32_t i, uint32_t j, bool upper, glm::dvec2 c[3]) {
  const double I = i, J = j, inv = 1.0 / T;
  if (upper) {
    c[0] = {(I + 1) * inv, J * inv};
    c[1] = {(I + 1) * inv, (J + 1) * inv};
    c[2] = {I * inv, (J + 1) * inv};
  } else {
    c[0] = {I * inv, J * inv};
    c[1] = {(I + 1) * inv, J * inv};
    c[2] = {I * inv, (J + 1) * inv};
  }
}

namespace {

// 3 floats per texel: mean(tri, corners) over each texel's sub-triangle, for the triangles `use`
// accepts (0 elsewhere).
template <typename Use, typename Mean>
std::vector<float> perTexelMean(const Scene& scene, const TexelLayout& layout, Use use, Mean mean) {
  std::vector<float> out(size_t{3} * layout.count, 0.0f);
  for (uint32_t tri = 0; tri < scene.triangles.size(); ++tri) {
    if (!use(scene.materialOf(scene.triangles[tri]))) continue;
    const uint32_t T = layout.res[tri];
    for (uint32_t j = 0; j < T; ++j)
      for (uint32_t i = 0; i + j < T; ++i)
        for (int up = 0; up < 2; ++up) {
          if (up && i + j >= T - 1) continue;
          const uint32_t texel = layout.offset[tri] + subTriangleIndex(T, i, j, up != 0);
          glm::dvec2 c[3];
          subTriangleCorners(T, i, j, up != 0, c);
          const glm::dvec3 v = mean(tri, c);
          for (int k = 0; k < 3; ++k) out[3 * size_t(texel) + size_t(k)] = float(v[k]);
        }
  }
  return out;
}

}  // namespace

std::vector<float> texelEmission(const Scene& scene, const TexelLayout& layout) {
  return perTexelMean(
      scene, layout, [](const Material& m) { return m.emissive(); },
      [&](uint32_t tri, const glm::dvec2 c[3]) { return scene.meanEmission(tri, c); });
}

std::vector<float> texelAlbedo(const Scene& scene, const TexelLayout& layout) {
  return perTexelMean(
      scene, layout, [](const Material&) { return true; },
      [&](uint32_t tri, const glm::dvec2 c[3]) { return scene.meanAlbedo(tri, c); });
}

std::vector<float> texelSpecular(const Scene& scene, const TexelLayout& layout) {
  return perTexelMean(
      scene, layout, [](const Material&) { return true; },
      [&](uint32_t tri, const glm::dvec2 c[3]) { return scene.meanSpecular(tri, c); });
}

TexelLayout TexelLayout::make(const Scene& scene, float texelEdge, uint32_t maxRes,
                              float specularEdge) {
  if (!(texelEdge > 0.0f)) throw std::invalid_argument("texel edge must be > 0");
  TexelLayout L;
  L.edge = texelEdge;
  uint64_t total = 0;
  for (const Triangle& t : scene.triangles) {
    // A sub-triangle of a right isosceles triangle with legs e has area e^2 / 2.
    const double a = t.area();
    const float e =
        (specularEdge > 0.0f && scene.materialOf(t).specular()) ? specularEdge : texelEdge;
    const double T = std::ceil(std::sqrt(2.0 * a) / e);
    const uint32_t res = static_cast<uint32_t>(std::clamp(T, 1.0, static_cast<double>(maxRes)));
    L.res.push_back(res);
    L.offset.push_back(static_cast<uint32_t>(total));
    L.texelArea.push_back(static_cast<float>(a / (double(res) * res)));
    total += uint64_t{res} * res;
    if (total >= (uint64_t{1} << 31)) throw std::invalid_argument("too many texels");
  }
  L.count = static_cast<uint32_t>(total);
  return L;
}

uint32_t TexelLayout::texelOf(uint32_t tri, float b1, float b2) const {
  const uint32_t T = res[tri];
  const float x = std::max(b1, 0.0f) * static_cast<float>(T);
  const float y = std::max(b2, 0.0f) * static_cast<float>(T);
  uint32_t i = std::min(static_cast<uint32_t>(x), T - 1);
  uint32_t j = std::min(static_cast<uint32_t>(y), T - 1);
  if (i + j > T - 1) {  // rounding pushed it past the hypotenuse
    if (i > j)
      i = T - 1 - j;
    else
      j = T - 1 - i;
  }
  const bool upper = (i + j < T - 1) && (x - float(i)) + (y - float(j)) > 1.0f;
  return offset[tri] + subTriangleIndex(T, i, j, upper);
}

float TexelLayout::areaOfTexel(uint32_t texel) const {
  return texelArea[triangleOfTexel(texel)];
}

uint32_t TexelLayout::triangleOfTexel(uint32_t texel) const {
  const auto it = std::upper_bound(offset.begin(), offset.end(), texel);
  return static_cast<uint32_t>(it - offset.begin()) - 1;
}

}  // namespace glcave::vlf
