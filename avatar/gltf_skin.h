// glTF 2.0 skins (tinygltf): the skinned primitives of the first skin as a SkinMesh, the
// node hierarchy, and the file's animations sampled (LINEAR, STEP; CUBICSPLINE through its
// key values) and mixed: cycles blended by weight with fades, one-shot actions over them,
// as Cal3D's CalMixer does for Cal3D characters. Joint j's skinning transform is
// global(joint j) * inverseBindMatrix j (glTF 2.0 spec, section 3.7.3).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "avatar/skin_mesh.h"

namespace glcave::avatar {

class GltfCharacter {
 public:
  // nullptr with one line in *error: "FILE: what" (not a skin, more than 4 joints per
  // vertex, an accessor past its buffer, a joint index past the skin, ...).
  static std::unique_ptr<GltfCharacter> load(const std::string& path, std::string* error);
  ~GltfCharacter();

  const SkinMesh& skinMesh() const { return mesh_; }
  // What loaded but not as the file asked (a base-colour image that cannot be read, a texture
  // on another TEXCOORD set): one line each, the part then drawn with its base colour factor.
  const std::vector<std::string>& warnings() const { return warnings_; }
  int jointCount() const { return static_cast<int>(joints_.size()); }
  int jointNode(int j) const { return joints_[static_cast<size_t>(j)]; }
  std::string jointName(int j) const;
  int jointId(const std::string& name) const;  // -1 when absent

  std::vector<std::string> animationNames() const;  // "animation0".. where unnamed
  int animationId(const std::string& name) const;
  float animationDuration(int id) const;

  // Mixer.
  bool blendCycle(const std::string& name, float weight, float delay, std::string* error);
  bool clearCycle(const std::string& name, float delay, std::string* error);
  bool executeAction(const std::string& name, float delay_in, float delay_out, float weight,
                     std::string* error);
  void update(float dt);  // advances time and poses every node
  // Poses every node at time t of animation `id` alone (-1: the rest pose); for tests.
  void poseAt(int id, float t);

  // Node transforms of the current pose (local rotation; model-space matrix).
  glm::quat nodeRotation(int node) const;
  glm::mat4 nodeGlobal(int node) const;
  void setJointRotationLocal(int j, const glm::quat& q);
  void setJointRotationAbsolute(int j, const glm::quat& q);
  // The same by joint id under the names Cal3dCharacter uses (for applyArmIk).
  glm::vec3 boneTranslationAbsolute(int j) const { return glm::vec3(nodeGlobal(jointNode(j))[3]); }
  glm::quat boneRotationAbsolute(int j) const;
  void setBoneRotationAbsolute(int j, const glm::quat& q) { setJointRotationAbsolute(j, q); }

  void palette(std::vector<Mat3x4>* out) const;

 private:
  struct Impl;
  GltfCharacter();
  void computeGlobals();
  std::unique_ptr<Impl> impl_;
  SkinMesh mesh_;
  std::vector<int> joints_;
  std::vector<std::string> warnings_;
};

}  // namespace glcave::avatar
