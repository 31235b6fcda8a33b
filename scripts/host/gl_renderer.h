// The host's own renderer: GL 3.3 core style (vertex arrays, buffers, textures, one GLSL 330
// program), so the shim can carry it to the walls. Shading (docs/scripting.md "Shading"):
// Lambert diffuse or glTF metallic-roughness from up to kMaxLights punctual lights (or a head
// light when the scene has none) plus the occluded ambient and the emission, with the glTF
// material's five textures, in linear colour, sRGB-encoded on output if asked. Perspective
// or orthographic cameras.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scripts/host/gltf_scene.h"
#include "scripts/host/scene_graph.h"

namespace glcave::host {

struct Camera {
  glm::vec3 eye{0, 1, 4}, target{0, 1, 0}, up{0, 1, 0};
  float fovy_degrees = 45;
  float znear = 0.05f, zfar = 1000;  // zfar 0: infinite (perspective only)
  float aspect = 0;                  // width / height; 0: the viewport's
  // Orthographic (glTF 2.0 3.10.3): the view volume is [-xmag, xmag] x [-ymag, ymag] x
  // [znear, zfar] in eye space, whatever the viewport's aspect; fovy and aspect unused.
  bool orthographic = false;
  float xmag = 1, ymag = 1;
};
// clipFromEye of the camera for a width x height viewport.
glm::mat4 projectionOf(const Camera& camera, int width, int height);

struct Shading {
  glm::vec3 ambient{0.2f};
  bool srgb_output = false;  // true: sRGB-encode the linear result (SetColorEncoding)
  bool pbr = false;          // glTF metallic-roughness shading (SetShadingModel("pbr"))
};

class GlRenderer {
 public:
  static constexpr int kMaxLights = 8;
  // Loads the GL entry points and builds the shader program; nullptr with *error on failure.
  static std::unique_ptr<GlRenderer> create(const std::function<void*(const char*)>& gl,
                                            std::string* error);
  ~GlRenderer();
  // Uploads a texture; returns its id.
  int addTexture(const TextureData& texture);
  // Uploads a mesh; textures[slot]: an id from addTexture for each of the material's texture
  // slots (TextureSlot), or -1 (nullptr: none). Returns its id.
  int add(const MeshData& mesh, const int* textures = nullptr);
  size_t meshes() const { return meshes_.size(); }
  // Clears to `clear` and draws the meshes at their world matrices from `camera` into a
  // width x height viewport, lit by `lights` (the first kMaxLights).
  void render(const Camera& camera, int width, int height, const float clear[4],
              const std::vector<SceneGraph::Draw>& draws,
              const std::vector<SceneGraph::Lit>& lights, const Shading& shading);

 private:
  struct Gl;
  // Vertex buffers: position, normal, texcoords 0 and 1, tangent.
  static constexpr int kBuffers = 5;
  struct Mesh {
    unsigned vao = 0, vbo[kBuffers] = {0, 0, 0, 0, 0}, ibo = 0;
    int count = 0;
    glm::vec4 color;
    glm::vec3 emissive;
    int textures[kTexSlots] = {-1, -1, -1, -1, -1};
    int maps = 0, uv_sets = 0;  // bit k: slot k has a texture, reads texcoords 1
    float metallic = 1, roughness = 1, normal_scale = 1, occlusion_strength = 1;
  };
  GlRenderer() = default;
  std::unique_ptr<Gl> gl_;
  unsigned program_ = 0;
  int u_clip_ = -1, u_model_ = -1, u_normal_ = -1, u_eye_ = -1, u_color_ = -1, u_emissive_ = -1,
      u_ambient_ = -1, u_srgb_ = -1, u_pbr_ = -1, u_metal_rough_ = -1, u_maps_ = -1,
      u_uv_sets_ = -1, u_map_params_ = -1, u_view_dir_ = -1, u_samplers_[kTexSlots] = {},
      u_count_ = -1, u_lpos_ = -1, u_ldir_ = -1, u_lcolor_ = -1, u_lparam_ = -1;
  void (*camera_)(const float* view, const float* projection) = nullptr;
  std::vector<Mesh> meshes_;
  std::vector<unsigned> textures_;
};

}  // namespace glcave::host
