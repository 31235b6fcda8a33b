// A Cal3D character (Debian's libcal3d 0.11): loaded from a .cfg model file or from its
// skeleton, mesh, animation and material files (XML .xsf/.xmf/.xaf/.xrf or binary
// .csf/.cmf/.caf/.crf), animated by Cal3D's CalMixer, posed further by IK and the tracked
// pose, and handed to the GPU skinner as a SkinMesh plus a bone palette per frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "avatar/skin_mesh.h"

class CalCoreAnimation;
class CalCoreModel;
class CalModel;

namespace glcave::avatar {

// Cal3D keeps its quaternions conjugated: CalVector *= q rotates by conj(q) in Hamilton's
// convention, and abs = local * parentAbs. These convert to glm's (w, x, y, z) rotations,
// for which abs = parentAbs * local.

class Cal3dCharacter {
 public:
  struct Files {
    std::string skeleton;
    std::vector<std::string> meshes, animations, materials;
    float scale = 1;
  };
  // Every load returns nullptr with one line in *error naming the file and what is wrong.
  static std::unique_ptr<Cal3dCharacter> loadCfg(const std::string& cfg_path, std::string* error);
  static std::unique_ptr<Cal3dCharacter> load(const Files& files, std::string* error);
  // A core model built in memory (avatar/assimp_character.h): skeleton with bone spaces set,
  // meshes, animations (ids in the core model, with their names) and materials; mesh_names
  // name the meshes in warnings, texture_dirs[m] is where material m's maps are looked for.
  struct InMemory {
    std::vector<std::string> animation_names, mesh_names, texture_dirs, warnings;
    std::vector<int> animation_ids;
  };
  static std::unique_ptr<Cal3dCharacter> fromCore(std::unique_ptr<CalCoreModel> core,
                                                  const InMemory& what);
  ~Cal3dCharacter();

  // Quirks met while loading (a skeleton header whose bone count disagrees with its bones, a
  // texture that is not there), one line each.
  const std::vector<std::string>& warnings() const { return warnings_; }

  CalCoreModel* coreModel() { return core_.get(); }
  CalModel* model() { return model_.get(); }

  // Animations by name (the file's stem: walk.caf is "walk").
  std::vector<std::string> animationNames() const { return animation_names_; }
  int animationId(const std::string& name) const;
  // Adds an animation built in memory (avatar/procedural_walk.h) under `name`; the character
  // owns it from then on. The CalModel is made again (its mixer is sized by the core model's
  // animation count), so call this before posing: cycles, actions and bone overrides set before
  // are dropped. False with one line in *error when the name is taken.
  bool addAnimation(const std::string& name, CalCoreAnimation* animation, std::string* error);
  bool blendCycle(const std::string& name, float weight, float delay, std::string* error);
  bool clearCycle(const std::string& name, float delay, std::string* error);
  bool executeAction(const std::string& name, float delay_in, float delay_out, float weight,
                     std::string* error);
  // Advances the mixer by dt seconds and poses the skeleton (CalMixer::updateAnimation and
  // updateSkeleton). Bone overrides (IK, head, setBoneRotation) come after this, each frame.
  void update(float dt);

  // Bones.
  int boneCount() const;
  int boneId(const std::string& name) const;  // -1 when absent
  std::string boneName(int id) const;
  int boneParent(int id) const;
  // Model-space pose of a bone (in glm's convention), and its local rotation.
  glm::quat boneRotationAbsolute(int id) const;
  glm::vec3 boneTranslationAbsolute(int id) const;
  glm::quat boneRotationLocal(int id) const;
  // Sets a bone's rotation relative to its parent, or its model-space rotation, and
  // recomputes it and its children.
  void setBoneRotationLocal(int id, const glm::quat& local);
  void setBoneRotationAbsolute(int id, const glm::quat& absolute);

  // The skinning transform of every bone (model space from bind space) for the current pose.
  void palette(std::vector<Mat3x4>* out) const;
  // The bind mesh with influences; part p is submesh s of mesh m in attachment order, see
  // vertexSource().
  const SkinMesh& skinMesh() const { return mesh_; }
  struct VertexSource {
    int mesh, submesh, vertex;
  };
  const std::vector<VertexSource>& vertexSource() const { return source_; }

 private:
  Cal3dCharacter();
  bool finish(const Files& files, std::string* error);
  void build(const std::vector<std::string>& mesh_names,
             const std::vector<std::string>& texture_dirs);
  std::unique_ptr<CalCoreModel> core_;
  std::unique_ptr<CalModel> model_;
  std::vector<std::string> warnings_, animation_names_;
  std::vector<int> animation_ids_;
  SkinMesh mesh_;
  std::vector<VertexSource> source_;
};

glm::quat fromCal(float x, float y, float z, float w);

// Frees an animation's tracks and their keyframes (libcal3d 0.11 leaks them otherwise); the
// animation is left without tracks.
void freeTracks(CalCoreAnimation* animation);

}  // namespace glcave::avatar
