// glTF 2.0 scenes for glcave-host (tinygltf from Debian): the default scene's node hierarchy
// with local transforms, triangle meshes in their own (mesh) space with their metallic-roughness
// material (factors and textures, gltf_material.cpp), KHR_lights_punctual lights and cameras.
// Every accessor is checked against its buffer before use.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace glcave::host {

// An RGBA8 image, rows in glTF order (the first row is texture coordinate v = 0). `srgb` and
// the sampler fields say how the renderer uploads it: colour textures (base colour, emissive)
// are sRGB encoded, the others linear (glTF 2.0 3.9); the sampler is the glTF texture's.
struct TextureData {
  std::string name;  // the image's uri or name, for messages
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
  bool srgb = true;
  // glTF sampler values (GL enums): wrap s/t, min/mag filters.
  int wrap_s = 10497, wrap_t = 10497, min_filter = 9987, mag_filter = 9729;
};

// The textures of a glTF metallic-roughness material, in the renderer's texture units.
enum TextureSlot {
  kBaseColorTex,
  kMetalRoughTex,
  kNormalTex,
  kOcclusionTex,
  kEmissiveTex,
  kTexSlots
};
const char* textureSlotName(int slot);  // the glTF property: "baseColorTexture", ...
inline bool slotIsSrgb(int slot) {
  return slot == kBaseColorTex || slot == kEmissiveTex;
}

// A material's texture: an image of SceneData::textures, sampled with the glTF texture's
// sampler through one of the primitive's two texture-coordinate slots.
struct TextureRef {
  int image = -1;  // -1: none
  int uv = 0;      // MeshData::texcoords[uv]
  int wrap_s = 10497, wrap_t = 10497, min_filter = 9987, mag_filter = 9729;
};

struct MeshData {
  std::vector<glm::vec3> positions;  // mesh space (LoadGltf's flattened callers: world)
  std::vector<glm::vec3> normals;    // unit
  // The (at most two) TEXCOORD_n sets the material's textures use, one per vertex; empty when
  // unused.
  std::vector<glm::vec2> texcoords[2];
  // With a normal texture: xyz the unit tangent (+u), w the handedness (bitangent =
  // cross(normal, tangent) * w, toward the image's up, -v), from TANGENT or derived.
  std::vector<glm::vec4> tangents;
  std::vector<uint32_t> indices;     // triangles
  glm::vec4 base_color{1, 1, 1, 1};  // linear (glTF baseColorFactor)
  glm::vec3 emissive{0, 0, 0};       // emissiveFactor (times the emissive texture)
  TextureRef maps[kTexSlots];
  float metallic = 1, roughness = 1;  // glTF metallicFactor, roughnessFactor (the "pbr" model)
  float normal_scale = 1;             // normalTexture.scale
  float occlusion_strength = 1;       // occlusionTexture.strength
};

// Tangents for a normal map from the triangles' positions and texture coordinates (slot `uv`):
// per triangle T = dP/du and B = -dP/dv (glTF's v runs down the image), summed at each vertex,
// made orthogonal to its normal (Gram-Schmidt); w = +1 where (N, T, B) is right-handed, else -1.
// A vertex whose triangles have no texture-space area gets some tangent perpendicular to N.
std::vector<glm::vec4> deriveTangents(const MeshData& mesh, int uv);

// A punctual light (KHR_lights_punctual): it sits at its node's origin and points down the
// node's -z axis.
struct LightData {
  enum Type { kDirectional, kPoint, kSpot } type = kPoint;
  glm::vec3 color{1, 1, 1};  // linear
  float intensity = 1;       // directional: lux-like scale; point/spot: candela-like (/d^2)
  float range = 0;           // 0: infinite
  float inner_cone = 0, outer_cone = 0.7853982f;  // spot, radians
};
// "directional" | "point" | "spot", or nullopt.
std::optional<LightData::Type> parseLightType(const std::string& s);
const char* lightTypeName(LightData::Type t);

// A glTF camera (2.0 section 3.10): it sits at its node's origin, looks down the node's -z
// axis with +y up.
struct CameraData {
  std::string name;
  bool orthographic = false;
  float yfov = 0;            // perspective: vertical field of view, radians, in (0, pi)
  float aspect = 0;          // perspective: width / height; 0: the viewport's
  float xmag = 0, ymag = 0;  // orthographic: half width and half height
  float znear = 0;
  float zfar = 0;  // 0: infinite (perspective only)
};

struct NodeData {
  std::string name;
  glm::vec3 translation{0};
  glm::vec4 rotation{0, 0, 0, 1};  // quaternion x, y, z, w
  glm::vec3 scale{1};
  std::vector<int> meshes;    // into SceneData::meshes
  int light = -1;             // into SceneData::lights
  int camera = -1;            // into SceneData::cameras
  std::vector<int> children;  // into SceneData::nodes
};

struct SceneData {
  std::vector<MeshData> meshes;
  std::vector<TextureData> textures;
  std::vector<LightData> lights;
  std::vector<CameraData> cameras;
  std::vector<NodeData> nodes;  // the glTF nodes
  std::vector<int> roots;       // the default scene's nodes
  size_t nodes_visited = 0;     // nodes reached from the roots (a node used twice counts twice)
  glm::vec3 min{0}, max{0};     // world bounds with the roots at the identity
};

// Loads .gltf (JSON, embedded or external buffers) or .glb. Nullopt with one line in *error:
// "file: what is wrong" (an unknown light type, a camera with an impossible projection, a texture
// image that cannot be read or decoded, a bad accessor, ...).
std::optional<SceneData> loadGltf(const std::string& path, std::string* error);

}  // namespace glcave::host
