#include "vlfplugin/shading.h"

#include <numbers>

namespace glcave::vlf {

RadianceTiles makeTiles(const Scene& scene, const TexelLayout& layout, const DirectionalLayout& dl,
                        const std::vector<float>& directional) {
  RadianceTiles tiles;
  if (!dl.any()) return tiles;
  tiles.psfs = dl.psfs;
  const size_t P = dl.psfs;
  tiles.row.assign(2 * scene.triangles.size(), RadianceTiles::kNone);
  uint64_t rows = 0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    if (dl.base[t] == DirectionalLayout::kNone) continue;
    const uint32_t T2 = layout.res[t] * layout.res[t];
    for (uint32_t side = 0; side < 2; ++side) {
      bool lit = false;
      for (uint32_t x = 0; x < T2 && !lit; ++x) {
        const float* src = directional.data() + (2 * (size_t{dl.base[t]} + x) + side) * P * 3;
        for (size_t i = 0; i < 3 * P; ++i)
          if (src[i] != 0.0f) {
            lit = true;
            break;
          }
      }
      if (!lit) continue;
      tiles.row[2 * t + side] = static_cast<uint32_t>(rows);
      for (uint32_t x = 0; x < T2; ++x) {
        const float* src = directional.data() + (2 * (size_t{dl.base[t]} + x) + side) * P * 3;
        tiles.data.insert(tiles.data.end(), src, src + 3 * P);
      }
      rows += T2;
    }
  }
  if (rows == 0) tiles.row.clear();
  return tiles;
}

SlotBlend blendSlots(const DirectionSet& dirs, const glm::dvec3& toEye, const glm::dvec3& n) {
  const DirectionLookup l = dirs.lookup(toEye);
  SlotBlend b;
  double sum = 0.0;
  double w[3];
  for (int c = 0; c < 3; ++c) {
    const glm::dvec3 d = l.reversed[c] ? -dirs.psfDirection(l.psf[c]) : dirs.psfDirection(l.psf[c]);
    w[c] = glm::dot(d, n) > 0.0 ? l.weight[c] : 0.0;
    sum += w[c];
    b.psf[c] = l.psf[c];
  }
  for (int c = 0; c < 3; ++c) b.weight[c] = sum > 0.0 ? static_cast<float>(w[c] / sum) : 0.0f;
  return b;
}

VlfShading::VlfShading(const VlfData& data)
    : d_(data), dirs_(std::make_unique<DirectionSet>(static_cast<int>(data.info.frequency))) {}

Color3f VlfShading::diffuse(uint32_t tri, uint32_t texel, uint32_t side) const {
  const float* E = d_.irradiance.data() + 6 * size_t{texel} + 3 * side;
  Color3f L = d_.albedoOf(tri, texel) * Color3f(E[0], E[1], E[2]) *
              static_cast<float>(1.0 / std::numbers::pi);
  if (side == 0) L += d_.emissionOf(tri, texel);
  return L;
}

Color3f VlfShading::directional(uint32_t tri, uint32_t texel, uint32_t side,
                                const glm::dvec3& toEye) const {
  if (!d_.tiles.has(tri, side)) return Color3f(0.0f);
  const glm::dvec3 n = glm::dvec3(d_.scene.triangles[tri].normal()) * (side ? -1.0 : 1.0);
  const SlotBlend b = blendSlots(*dirs_, toEye, n);
  const size_t row = d_.tiles.row[2 * tri + side] + (texel - d_.layout.offset[tri]);
  Color3f L(0.0f);
  for (int c = 0; c < 3; ++c) {
    const float* v = d_.tiles.data.data() + (row * d_.tiles.psfs + b.psf[c]) * 3;
    L += b.weight[c] * Color3f(v[0], v[1], v[2]);
  }
  return L;
}

Color3f VlfShading::radiance(uint32_t tri, float b1, float b2, const glm::dvec3& toEye) const {
  const uint32_t texel = d_.layout.texelOf(tri, b1, b2);
  const glm::dvec3 n(d_.scene.triangles[tri].normal());
  const uint32_t side = glm::dot(n, toEye) >= 0.0 ? 0u : 1u;
  return diffuse(tri, texel, side) + directional(tri, texel, side, toEye);
}

}  // namespace glcave::vlf
