// VLF scene: triangles with per-surface ids and the VLF material model, loaded from OBJ/MTL.
// Material model (docs/vlf.md): Kd = diffuse albedo, Ke = emitted radiance (front side only, the
// side of the counter-clockwise winding normal), Ks = specular reflectance with Ns >= kMirrorNs a
// perfect mirror, else a glossy lobe cos^Ns about the mirror direction (normalised per outgoing
// direction). Kd + Ks <= 1 per channel; reflection acts on both sides.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace glcave::vlf {

using Point3f = glm::vec3;
using Vector3f = glm::vec3;
using Color3f = glm::vec3;

struct Material {
  std::string name;
  Color3f kd{0.8f};  // diffuse albedo
  Color3f ke{0.0f};  // emitted radiance (W sr^-1 m^-2 per channel)
  Color3f ks{0.0f};  // specular reflectance
  float ns = 0.0f;   // Phong exponent of the glossy lobe; >= kMirrorNs: perfect mirror
  static constexpr float kMirrorNs = 1000.0f;
  bool specular() const { return ks.x > 0.0f || ks.y > 0.0f || ks.z > 0.0f; }
  bool mirror() const { return specular() && ns >= kMirrorNs; }
  bool emissive() const { return ke.x > 0.0f || ke.y > 0.0f || ke.z > 0.0f; }
};

// A surface is one (OBJ group/object, material) pair: the unit the coplanar-ordering rule and the
// renderer's face ids refer to.
struct Surface {
  std::string name;
  uint32_t material = 0;
};

struct Triangle {
  Point3f p[3];
  uint32_t surface = 0;
  uint32_t material = 0;
  Vector3f normal() const;  // unit, from the winding p0 -> p1 -> p2
  float area() const;
};

struct Bounds3f {
  Point3f lo{0.0f}, hi{0.0f};
  Point3f center() const { return 0.5f * (lo + hi); }
  float diagonal() const { return glm::length(hi - lo); }
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Surface> surfaces;
  std::vector<Triangle> triangles;
  Bounds3f bounds;
  uint32_t degenerateRefused = 0;  // zero-area triangles dropped on load
  uint32_t duplicatesDropped = 0;  // triangles with the same three vertices as an earlier one

  const Material& materialOf(const Triangle& t) const { return materials[t.material]; }
  uint32_t emissiveTriangleCount() const;
  // Recomputes bounds, refuses zero-area triangles (counted in degenerateRefused) and drops
  // exact duplicates of an earlier triangle (same vertex positions in any order; counted in
  // duplicatesDropped): a doubled face would shadow itself and renderers would pick either copy.
  void finalize();
};

// Loads an OBJ (and its MTL). On failure returns nullopt and sets *error to one line naming the
// file and the reason. Warnings (e.g. degenerate triangles refused) go to *warning when given.
std::optional<Scene> loadObj(const std::string& path, std::string* error,
                             std::string* warning = nullptr);

}  // namespace glcave::vlf
