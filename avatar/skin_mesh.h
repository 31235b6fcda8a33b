// A skinned mesh as the GPU skinner takes it, whatever file it came from (Cal3D or glTF):
// vertices with up to four bone influences, triangles, and the split into bone palettes
// small enough for the vertex shader's uniforms (what CalHardwareModel does for Cal3D).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "avatar/skin_math.h"
#include "avatar/texture_io.h"

namespace glcave::avatar {

struct SkinVertex {
  glm::vec3 position{0};
  glm::vec3 normal{0, 0, 1};
  glm::vec2 uv{0};
  Influences influences;  // bone ids of the skeleton
};

struct SkinPart {                 // one material's triangles (a Cal3D submesh, a glTF primitive)
  std::vector<uint32_t> indices;  // into SkinMesh::vertices, three per triangle
  glm::vec4 diffuse{0.8f, 0.8f, 0.8f, 1};
  std::string texture;  // path of the colour map, empty for none
  // Or the colour map itself, decoded (a glTF image): rows in the order its v coordinate runs
  // (glTF's first row is v = 0), so it is uploaded as is and sampled at the vertex uv.
  std::shared_ptr<const TextureImage> image;
};

struct SkinMesh {
  std::vector<SkinVertex> vertices;
  std::vector<SkinPart> parts;
  int bone_count = 0;
  float size() const;  // the bounding box diagonal
};

// The mesh skinned on the CPU with `palette` (one matrix per skeleton bone), as the GPU
// skinner draws it in `mode`, in model space: positions, and unit normals (LBS: the normal
// through the weighted matrices' linear parts, renormalised; DQS: rotated by the blended dual
// quaternion). A vertex naming a bone past the palette, or every vertex of an empty palette,
// stays in its bind pose. For whoever needs the skinned surface off the GPU (the VLF's
// shadow and reflection passes).
void skinOnCpu(const SkinMesh& mesh, const std::vector<Mat3x4>& palette, Skinning mode,
               std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals);

// One draw of the split mesh: its vertices refer to palette slots 0..bones.size()-1, and
// bones[slot] is the skeleton bone of that slot.
struct PaletteBatch {
  int part = 0;
  std::vector<int> bones;
  std::vector<SkinVertex> vertices;  // influences rewritten to palette slots
  std::vector<uint32_t> indices;     // into this batch's vertices
  std::vector<uint32_t> source;      // SkinMesh vertex index of each batch vertex
};

// Greedy split, triangle by triangle, into batches of at most max_bones bones each. Returns
// false with *error when one triangle alone needs more (3 vertices x 4 influences = 12 is the
// most any triangle needs, so max_bones >= 12 always succeeds).
bool splitPalettes(const SkinMesh& mesh, int max_bones, std::vector<PaletteBatch>* batches,
                   std::string* error);

}  // namespace glcave::avatar
