// The .vlf file (version 2): a 40-byte little-endian header, then a zlib-compressed payload.
//   0  8  magic "GLCAVVLF"        8  u32 version (1)        12 u32 flags (0)
//   16 u64 payload bytes (raw)    24 u64 payload bytes (compressed)
//   32 u32 CRC-32 of the raw payload                       36 u32 CRC-32 of bytes 0..35
// Payload: bake parameters, materials, surfaces, triangles (positions, surface, material, texel
// resolution), irradiance (6 float32 per texel: front rgb, back rgb), radiance tiles of the
// non-diffuse surfaces (per triangle side: absent, or one row of PSF-count RGB float32 per texel).
// Optional section, only when header flag kFlagEmitterVisibility is set (files without it are
// byte for byte the version-2 files readers before it wrote): the emitters' static visibility
// (EmitterVisibility, docs/vlf-dynamic.md), u32 groups, per group u32 surface id, then
// 2 float32 per texel (front, back). Optional per-texel emission (kFlagTexelEmission) after it,
// then optional per-texel diffuse albedo (kFlagTexelAlbedo), then optional per-texel specular
// reflectance (kFlagTexelSpecular).
// See docs/vlf.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vlfplugin/scene.h"
#include "vlfplugin/texels.h"

namespace glcave::vlf {

inline constexpr uint32_t kVlfVersion = 2;
inline constexpr uint32_t kFlagEmitterVisibility = 1;  // header flag: the optional section follows
// Header flag: per-texel emission follows (after the emitter visibility when both are set): u32
// texel count, then 3 float32 per texel (front-side Le). Written only for textured emitters.
inline constexpr uint32_t kFlagTexelEmission = 2;
// Header flag: per-texel diffuse albedo follows (last): u32 texel count, then 3 float32 per texel
// in 0..1 (both sides). Written only for scenes with an albedo (base-colour, map_Kd) texture.
inline constexpr uint32_t kFlagTexelAlbedo = 4;
// Header flag: per-texel specular reflectance follows (last): u32 texel count, then 3 float32 per
// texel in 0..1 (both sides). Written only for scenes with a specular texture (a textured metallic
// glTF material); older files lack it and every texel has its material's Ks.
inline constexpr uint32_t kFlagTexelSpecular = 8;

struct BakeInfo {
  uint32_t frequency = 0, resolution = 0, iterations = 0;
  float texelEdge = 0.0f;
  uint32_t accumulation = 0;  // 0 float32, 1 float64
  uint64_t crossings = 0;
  double bakeSeconds = 0.0, finalResidual = 0.0;
};

// View-dependent radiance Ls(direction, surface point) of the non-diffuse surfaces only: a tile
// per (triangle, side) that holds any light, one row per texel, one RGB per PSF slot (the PSF's
// direction on that side's hemisphere). Diffuse triangles and dark sides have no tile.
struct RadianceTiles {
  static constexpr uint32_t kNone = UINT32_MAX;
  uint32_t psfs = 0;
  std::vector<uint32_t> row;  // 2 per triangle (front, back): first row of its tile, or kNone
  std::vector<float> data;    // rows x psfs x RGB
  uint64_t rows() const { return psfs ? data.size() / (size_t{3} * psfs) : 0; }
  bool has(uint32_t tri, uint32_t side) const {
    return !row.empty() && row[2 * tri + side] != kNone;
  }
};

// Static visibility of each shadow-mapped emitter (docs/vlf-dynamic.md): an emitter group is an
// emissive surface (one material, so one Ke). Per group and texel side, the direct irradiance the
// group gives that texel side with the static scene's occlusion, divided by the group's Ke (the
// same scalar for every channel): E_direct,group = Ke * factor. Dynamic shadows darken by
// Kd / pi * Ke * factor * (1 - V_dynamic), so a texel side in static shadow (factor 0) is never
// darkened again.
struct EmitterVisibility {
  std::vector<uint32_t> surfaces;  // the groups: emissive surface ids
  std::vector<float> factor;       // groups x texels x 2 (front, back), m^0 (irradiance / Ke)
  bool empty() const { return surfaces.empty(); }
  float at(size_t group, uint32_t texel, uint32_t side, uint32_t texels) const {
    return factor[(group * texels + texel) * 2 + side];
  }
};

struct VlfData {
  BakeInfo info;
  Scene scene;
  TexelLayout layout;
  std::vector<float> irradiance;
  RadianceTiles tiles;
  EmitterVisibility emitters;  // empty unless baked with BakeOptions::emitterVisibility
  // Front-side emitted radiance per texel (3 floats), when the scene has textured emitters (the
  // file does not hold the textures); empty: every texel emits its material's Ke.
  std::vector<float> emission;
  Color3f emissionOf(uint32_t tri, uint32_t texel) const {
    if (emission.empty()) return scene.materialOf(scene.triangles[tri]).ke;
    const float* e = emission.data() + 3 * size_t{texel};
    return Color3f(e[0], e[1], e[2]);
  }
  // Diffuse albedo per texel (3 floats, both sides), when the scene has albedo textures; empty:
  // every texel has its material's Kd.
  std::vector<float> albedo;
  Color3f albedoOf(uint32_t tri, uint32_t texel) const {
    if (albedo.empty()) return scene.materialOf(scene.triangles[tri]).kd;
    const float* a = albedo.data() + 3 * size_t{texel};
    return Color3f(a[0], a[1], a[2]);
  }
  // Specular reflectance per texel (3 floats, both sides), when the scene has specular textures
  // (the radiance tiles already carry it: the bake scales each texel's reflection by it); empty:
  // every texel has its material's Ks.
  std::vector<float> specular;
  Color3f specularOf(uint32_t tri, uint32_t texel) const {
    if (specular.empty()) return scene.materialOf(scene.triangles[tri]).ks;
    const float* k = specular.data() + 3 * size_t{texel};
    return Color3f(k[0], k[1], k[2]);
  }
};

bool writeVlf(const std::string& path, const VlfData& data, std::string* error,
              uint64_t* fileBytes = nullptr);
std::optional<VlfData> readVlf(const std::string& path, std::string* error);

}  // namespace glcave::vlf
