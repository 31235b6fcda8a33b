// VLF scene: triangles with per-surface ids and the VLF material model, loaded from OBJ/MTL or
// glTF 2.0 (scene_gltf.cpp; the glTF material mapping is in docs/vlf.md).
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

// A linear-RGB image read as a function of (u, v), v = 0 the first (top) row, as glTF's
// convention (the OBJ loader flips its v). Texel (x, y) is centred at ((x + 1/2) / width,
// (y + 1/2) / height). The function is the texture as GL's magnification filter reconstructs it
// (docs/vlf.md "Texture filtering"): Nearest piecewise constant (texel (x, y) covers
// [x, x + 1) / width x [y, y + 1) / height), Linear the bilinear interpolation of the four
// nearest texel centres; beyond an edge the wrap modes pick the texels (as GL: repeat, clamp to
// edge, mirrored repeat). meanOver is that function's exact mean over a triangle in UV space (a
// box filter over the footprint: per texel cell the clipped polygon's area, or its moments for
// the bilinear case).
struct Texture {
  enum class Wrap : uint8_t { Repeat, Clamp, Mirror };
  enum class Filter : uint8_t { Nearest, Linear };
  std::string name;
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear, rows top to bottom, 3 per texel
  Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
  Filter filter = Filter::Nearest;
  // The sampler asks for mipmaps (glTF minFilter 9984..9987, or no minFilter: glcave-host's
  // default 9987): meanOver's sampled fallback for footprints of millions of texels reads the mip
  // level of its samples' spacing instead of single texels (docs/vlf.md "Texture filtering").
  bool mipmaps = false;
  Color3f texel(long x, long y) const;  // wrapped indices
  // Texel (x, y) of mip level L: the mean of the 2^L x 2^L block of texels it covers (wrapped).
  Color3f mipTexel(int level, long x, long y) const;
  Color3f at(const glm::vec2& uv) const;  // the filtered function at a point
  // Mean over the triangle with these UV corners (the value at its centroid if it has no UV
  // area).
  glm::dvec3 meanOver(const glm::dvec2 uv[3]) const;
};

struct Material {
  std::string name;
  Color3f kd{0.8f};  // diffuse albedo
  Color3f ke{0.0f};  // emitted radiance (W sr^-1 m^-2 per channel)
  Color3f ks{0.0f};  // specular reflectance
  float ns = 0.0f;   // Phong exponent of the glossy lobe; >= kMirrorNs: perfect mirror
  // Emission texture (index into Scene::textures) multiplying ke per point, or -1: Le = ke.
  int32_t emissionTexture = -1;
  // Diffuse-albedo texture (index into Scene::textures) multiplying kd per point, or -1: the
  // albedo is kd everywhere. Texture values are <= 1 (8/16-bit images), so kd x texel <= kd.
  int32_t albedoTexture = -1;
  // Specular-reflectance texture (index into Scene::textures; glTF: the base colour of a textured
  // metallic material) at the triangle's uvAlbedo, or -1: Ks is ks everywhere. With a texture
  // Ks(point) = ksFactor x texel, and ks holds that product's mean over the glTF primitive (what
  // per-material users see: the mirror/glossy classification; the dynamic layer's reflections
  // take each texel's Ks, VlfData::specular).
  int32_t specularTexture = -1;
  Color3f ksFactor{0.0f};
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
  glm::vec2 uv[3]{};        // texture coordinates (of the emission texture), glTF convention
  glm::vec2 uvAlbedo[3]{};  // texture coordinates of the albedo texture (glTF: its TEXCOORD_n)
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
  std::vector<Texture> textures;
  Bounds3f bounds;
  uint32_t degenerateRefused = 0;  // zero-area triangles dropped on load
  uint32_t duplicatesDropped = 0;  // triangles with the same three vertices as an earlier one

  const Material& materialOf(const Triangle& t) const { return materials[t.material]; }
  // A copy without the textures (no material refers to one), as a .vlf holds the scene.
  Scene withoutTextures() const;
  uint32_t emissiveTriangleCount() const;
  bool hasTexturedEmitters() const;
  // Emitted radiance (front side) at the point with barycentrics (1 - b1 - b2, b1, b2) of
  // triangle tri: ke, times the emission texture at the interpolated UV when there is one.
  Color3f emission(uint32_t tri, double b1, double b2) const;
  // Mean emitted radiance over the sub-triangle of tri with corners c[3] in (b1, b2), exact for
  // the filtered texture (Texture::meanOver); meanEmission(tri) over the whole triangle.
  glm::dvec3 meanEmission(uint32_t tri, const glm::dvec2 c[3]) const;
  glm::dvec3 meanEmission(uint32_t tri) const;
  bool hasTexturedAlbedo() const;
  // Diffuse albedo at a point: kd, times the albedo texture at the interpolated UV when there is
  // one; meanAlbedo over a sub-triangle (exact for the filtered texture, Texture::meanOver).
  Color3f albedo(uint32_t tri, double b1, double b2) const;
  glm::dvec3 meanAlbedo(uint32_t tri, const glm::dvec2 c[3]) const;
  bool hasTexturedSpecular() const;
  // Specular reflectance at a point: ks, or ksFactor x the specular texture at the interpolated
  // uvAlbedo; meanSpecular over a sub-triangle (exact for the filtered texture).
  Color3f specular(uint32_t tri, double b1, double b2) const;
  glm::dvec3 meanSpecular(uint32_t tri, const glm::dvec2 c[3]) const;
  // Recomputes bounds, refuses zero-area triangles (counted in degenerateRefused) and drops
  // exact duplicates of an earlier triangle (same vertex positions in any order; counted in
  // duplicatesDropped): a doubled face would shadow itself and renderers would pick either copy.
  void finalize();
  // The end of every loader: finalize(); "" when there are triangles, else why not; the
  // triangles refused or dropped on the way said in *warning (when given), naming `path`.
  std::string finishLoad(const std::string& path, std::string* warning);
};

// Loads an OBJ (and its MTL). On failure returns nullopt and sets *error to one line naming the
// file and the reason. Warnings (e.g. degenerate triangles refused) go to *warning when given.
// An MTL map_Ke image multiplies Ke (Ke 0 with a map_Ke counts as Ke 1), a map_Kd image Kd; their
// v is flipped to the glTF convention; images are sRGB-decoded, nearest-filtered, repeated (or
// clamped with the map's -clamp on).
std::optional<Scene> loadObj(const std::string& path, std::string* error,
                             std::string* warning = nullptr);

// Loads a glTF 2.0 scene (.gltf with its buffers and images, or .glb), docs/vlf.md "glTF".
std::optional<Scene> loadGltf(const std::string& path, std::string* error,
                              std::string* warning = nullptr);

// loadGltf for a path ending in .gltf or .glb (any case), else loadObj.
std::optional<Scene> loadScene(const std::string& path, std::string* error,
                               std::string* warning = nullptr);

// The point of triangle (a, b, c) closest to p.
glm::dvec3 closestOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                             const glm::dvec3& c);

}  // namespace glcave::vlf
