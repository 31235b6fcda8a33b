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

}  // namespace glcave::vlf::testing
