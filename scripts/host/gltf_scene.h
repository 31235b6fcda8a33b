// glTF 2.0 scenes for glcave-host (tinygltf from Debian): the default scene's nodes flattened
// into world-space triangle meshes with their material's base colour and emission. Every
// accessor is checked against its buffer before use.
#pragma once

#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

namespace glcave::host {

struct MeshData {
  std::vector<glm::vec3> positions;  // world space
  std::vector<glm::vec3> normals;    // world space, unit
  std::vector<uint32_t> indices;     // triangles
  glm::vec4 base_color{1, 1, 1, 1};
  glm::vec3 emissive{0, 0, 0};
};

struct SceneData {
  std::vector<MeshData> meshes;
  size_t nodes = 0;
  glm::vec3 min{0}, max{0};  // world bounds
};

// Loads .gltf (JSON, embedded or external buffers) or .glb. Nullopt with one line in *error:
// "file: what is wrong".
std::optional<SceneData> loadGltf(const std::string& path, std::string* error);

}  // namespace glcave::host
