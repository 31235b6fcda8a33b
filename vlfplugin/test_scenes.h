// Tiny scenes for the VLF unit tests (header only, test use).
#pragma once

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "vlfplugin/scene.h"

namespace glcave::vlf::testing {

inline uint32_t addMaterial(Scene& s, Color3f kd, Color3f ke = Color3f(0.0f)) {
  Material m;
  m.name = "m" + std::to_string(s.materials.size());
  m.kd = kd;
  m.ke = ke;
  s.materials.push_back(m);
  return static_cast<uint32_t>(s.materials.size() - 1);
}

inline uint32_t addSurface(Scene& s, uint32_t material) {
  s.surfaces.push_back(Surface{"s" + std::to_string(s.surfaces.size()), material});
  return static_cast<uint32_t>(s.surfaces.size() - 1);
}

// Quad a b c d (counter-clockwise seen from its front) as triangles (a b c), (a c d).
inline void addQuad(Scene& s, uint32_t surface, Point3f a, Point3f b, Point3f c, Point3f d) {
  const uint32_t m = s.surfaces[surface].material;
  s.triangles.push_back(Triangle{{a, b, c}, surface, m});
  s.triangles.push_back(Triangle{{a, c, d}, surface, m});
}

// Axis-aligned box, six faces (one surface each), normals inward (inward = true) or outward.
inline void addBox(Scene& s, Point3f lo, Point3f hi, uint32_t material, bool inward) {
  const Point3f v[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                        {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                        {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  // Outward-facing quads (counter-clockwise seen from outside).
  const std::array<std::array<int, 4>, 6> faces{
      {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}}};
  for (const auto& f : faces) {
    const uint32_t id = addSurface(s, material);
    if (inward)
      addQuad(s, id, v[f[3]], v[f[2]], v[f[1]], v[f[0]]);
    else
      addQuad(s, id, v[f[0]], v[f[1]], v[f[2]], v[f[3]]);
  }
}

inline std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A 4 x 4 m metallic mirror floor (Kd 0) under a 1 m² down-facing lamp (Ke 5) 1 m above it, a
// white diffuse back wall (z = -2) and ceiling (y = 1.5). textured: the floor's Ks is 0.9 x a
// 2 x 1 nearest texture, red for x < 0 and blue beyond (Material::specularTexture, as a textured
// metallic glTF material loads; ks the mean 0.45 0 0.45); else the untextured Ks 0.45 0 0.45.
inline Scene metalFloorScene(bool textured) {
  Scene s;
  Texture t;
  t.name = "split";
  t.width = 2;
  t.height = 1;
  t.rgb = {1, 0, 0, 0, 0, 1};
  t.wrapS = t.wrapT = Texture::Wrap::Clamp;
  s.textures.push_back(t);
  Material metal;
  metal.name = "metal";
  metal.kd = Color3f(0.0f);
  metal.ks = Color3f(0.45f, 0.0f, 0.45f);
  metal.ns = 2 * Material::kMirrorNs;
  if (textured) {
    metal.specularTexture = 0;
    metal.ksFactor = Color3f(0.9f);
  }
  s.materials.push_back(metal);
  const uint32_t floor = addSurface(s, 0);
  const uint32_t lamp = addSurface(s, addMaterial(s, Color3f(0.0f), Color3f(5.0f)));
  const uint32_t white = addMaterial(s, Color3f(0.8f));
  addQuad(s, floor, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2});
  for (Triangle& tri : s.triangles)
    for (int k = 0; k < 3; ++k)
      tri.uvAlbedo[k] = {(tri.p[k].x + 2.0f) / 4.0f, (tri.p[k].z + 2.0f) / 4.0f};
  addQuad(s, lamp, {-0.5f, 1, -0.5f}, {0.5f, 1, -0.5f}, {0.5f, 1, 0.5f}, {-0.5f, 1, 0.5f});
  addQuad(s, addSurface(s, white), {-2, 0, -2}, {2, 0, -2}, {2, 1.5f, -2}, {-2, 1.5f, -2});
  addQuad(s, addSurface(s, white), {-2, 1.5f, -2}, {2, 1.5f, -2}, {2, 1.5f, 2}, {-2, 1.5f, 2});
  s.finalize();
  return s;
}

}  // namespace glcave::vlf::testing
