// GPU skinning in GLSL 330: the mesh goes to a vertex buffer once; each frame only the bone
// palette changes (3 rows per bone for linear blend skinning, 48 bytes; a dual quaternion
// per bone for DQS, 32 bytes), uploaded as uniforms per palette batch. LBS or DQS is chosen
// per skinner (per character) at run time. The skinned positions can be read back through
// transform feedback, which is how the tests compare them with the CPU. Parts with a colour
// map (JPEG/PNG/TGA/BMP) are textured.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avatar/skin_mesh.h"

namespace glcave::avatar {

struct GlApi;  // the GL 3.3 entry points, resolved through the host's loader

class GpuSkinner {
 public:
  using GetProc = std::function<void*(const char*)>;
  // Uploads `mesh` (split into palettes of at most max_bones bones; 0: as many as the GL's
  // vertex uniform limit allows, at most 256; tests force small palettes to exercise the
  // split). nullptr with one line in *error.
  static std::unique_ptr<GpuSkinner> create(const GetProc& gl, const SkinMesh& mesh, int max_bones,
                                            std::string* error);
  ~GpuSkinner();

  int maxBones() const { return max_bones_; }
  // Colour maps that could not be decoded (those parts draw with their diffuse colour).
  const std::vector<std::string>& warnings() const { return warnings_; }
  const std::vector<PaletteBatch>& batches() const { return batches_; }
  void setSkinning(Skinning s) { mode_ = s; }
  Skinning skinning() const { return mode_; }

  // The bone transforms of this frame (model space from bind space), one per skeleton bone.
  void setPalette(const std::vector<Mat3x4>& bones);
  // Draws with depth test on; restores the program and vertex array it found bound.
  void draw(const glm::mat4& clip_from_world, const glm::mat4& world_from_model,
            const glm::vec3& eye);
  // Bytes of bone data the last draw uploaded (what the stream must carry per frame).
  size_t paletteBytesLastDraw() const { return last_bytes_; }

  // Replaces a stage of both programs. Vertex: the text after the built-in prelude (inputs,
  // uniforms, and `void glcaveSkin(out vec3 position, out vec3 normal)` of the mode), which
  // must define main(); fragment: a whole GLSL 330 shader. Empty source: the built-in one.
  // On a compile or link error nothing changes and *error holds the GL's log, one line.
  bool setShader(const std::string& stage, const std::string& source, std::string* error);

  // Skins every batch vertex on the GPU with the current palette and mode and reads back
  // the model-space positions and normals, in batch order (batches()[b].source maps them).
  bool capture(std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals,
               std::string* error);

 private:
  GpuSkinner() = default;
  struct Program {
    unsigned id = 0;
    int clip = -1, world = -1, eye = -1, diffuse = -1, bones = -1, texture = -1, has_texture = -1;
  };
  bool build(Skinning mode, bool capture, const std::string& vertex_main,
             const std::string& fragment, Program* out, std::string* error);
  void uploadBatch(const Program& p, const PaletteBatch& b);

  std::unique_ptr<GlApi> gl_;
  std::vector<PaletteBatch> batches_;
  std::vector<glm::vec4> diffuse_;  // per batch
  std::vector<int> first_index_, first_vertex_;
  std::vector<unsigned> textures_, batch_texture_;  // GL names; per batch 0 = none
  std::vector<std::string> warnings_;
  unsigned vao_ = 0, vbo_ = 0, ibo_ = 0, tf_buffer_ = 0;
  int max_bones_ = 0;
  Skinning mode_ = Skinning::Lbs;
  Program draw_[2], capture_[2];
  std::string vertex_main_, fragment_;
  std::vector<Mat3x4> lbs_;
  std::vector<DualQuat> dqs_;
  std::vector<glm::vec4> scratch_;
  size_t last_bytes_ = 0;
  size_t total_vertices_ = 0;
};

}  // namespace glcave::avatar
