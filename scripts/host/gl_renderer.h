// The host's own renderer: GL 3.3 core style (vertex arrays, buffers, one GLSL 330 program),
// so the shim can carry it to the walls. Diffuse shading with a head light and emission.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scripts/host/gltf_scene.h"

namespace glcave::host {

struct Camera {
  glm::vec3 eye{0, 1, 4}, target{0, 1, 0}, up{0, 1, 0};
  float fovy_degrees = 45;
};

class GlRenderer {
 public:
  // Loads the GL entry points and builds the shader program; nullptr with *error on failure.
  static std::unique_ptr<GlRenderer> create(const std::function<void*(const char*)>& gl,
                                            std::string* error);
  ~GlRenderer();
  void add(const MeshData& mesh);
  size_t meshes() const { return meshes_.size(); }
  // Clears to `clear` and draws every mesh from `camera` into a width x height viewport.
  void render(const Camera& camera, int width, int height, const float clear[4]);

 private:
  struct Gl;
  struct Mesh {
    unsigned vao = 0, vbo[2] = {0, 0}, ibo = 0;
    int count = 0;
    glm::vec4 color;
    glm::vec3 emissive;
  };
  GlRenderer() = default;
  std::unique_ptr<Gl> gl_;
  unsigned program_ = 0;
  int u_clip_ = -1, u_eye_ = -1, u_color_ = -1, u_emissive_ = -1;
  void (*camera_)(const float* view, const float* projection) = nullptr;
  std::vector<Mesh> meshes_;
};

}  // namespace glcave::host
