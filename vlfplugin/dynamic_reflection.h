// Reflections of dynamic objects in the VLF scene's mirrors (docs/vlf-dynamic.md). The static
// reflection is already in the VLF's radiance tiles; these passes add the dynamic objects only.
// Planar mirrors (material Ks with Ns >= 1000; a surface whose triangles all lie in one plane):
// per plane, offscreen at the viewport's size, (a) a stencil mask of the mirror's pixels and the
// mirror's diffuse radiance Le + Kd E / pi there, (b) the static scene reflected by the mirror
// matrix M = I - 2 n n^T (with the plane offset: x' = x - 2 (n.x - d) n) into depth, with a user
// clip plane (gl_ClipDistance) removing what is behind the mirror and the front-face winding
// flipped (M has determinant -1), then the dynamic objects reflected, where the stencil allows:
// mirror diffuse part + Ks x object radiance (the object hides the static reflection behind it);
// (c) composited into the caller's framebuffer on the mirror's own triangles, depth-tested
// against the caller's depth, only where a reflected object was drawn.
// Curved mirrors (a mirror surface not in one plane): a cube environment map of the dynamic
// objects rendered at the surface's centre, sampled by the view vector reflected about the
// surface's smoothed normal (approximate: no parallax from the centre).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vlfplugin/dynamic_gl.h"

namespace glcave::vlf {

struct MirrorPlane {
  uint32_t surface = 0;
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit; the plane is normal . x = offset
  float offset = 0.0f;
  // The material's Ks (for a textured metal its mean); the passes take each texel's own
  // (VlfData::specularOf, specularFetch in kDynStaticCommon).
  glm::vec3 ks{0.0f};
  std::vector<uint32_t> triangles;
  // The reflection about the plane: x' = x - 2 (n.x - d) n (a 4x4 of determinant -1).
  glm::mat4 reflection() const;
};
struct CurvedMirror {
  uint32_t surface = 0;
  glm::vec3 centre{0.0f}, ks{0.0f};  // ks: as MirrorPlane's
  std::vector<uint32_t> triangles;
};
// Mirror surfaces of a VLF scene: planar when every triangle of the surface lies in one plane
// (normals within 1e-3 rad, vertices within 1e-5 of the scene diagonal), else curved.
void findMirrors(const Scene& scene, std::vector<MirrorPlane>* planes,
                 std::vector<CurvedMirror>* curved);

struct DynamicReflectionOptions {
  int envMapSize = 128;  // cube face texels per side, per curved mirror
};

class DynamicReflections {
 public:
  static std::unique_ptr<DynamicReflections> create(DynamicScene& scene,
                                                    const DynamicReflectionOptions& options,
                                                    std::string* error);
  ~DynamicReflections();
  // All mirrors (planar and curved) into the bound framebuffer at the current viewport; the
  // caller's GL state is put back. Pixels of no mirror, or of a mirror where no object is
  // reflected, are not written.
  bool draw(const DynamicView& view, std::string* error);
  const std::vector<MirrorPlane>& planes() const { return planes_; }
  const std::vector<CurvedMirror>& curved() const { return curved_; }

 private:
  DynamicReflections(DynamicScene& s) : scene_(s) {}
  bool framebuffers(int w, int h, std::string* error);
  bool drawPlane(size_t k, const DynamicView& view, const Camera& cam, const GLint* vp);
  bool drawCurved(size_t k, const DynamicView& view, const Camera& cam, const GLint* vp);
  DynamicScene& scene_;
  DynamicReflectionOptions options_;
  std::vector<MirrorPlane> planes_;
  std::vector<CurvedMirror> curved_;
  struct Mesh {
    GLuint vao = 0, vbo = 0;
    GLsizei vertices = 0;
  };
  std::vector<Mesh> planeMeshes_, curvedMeshes_;
  std::vector<GLuint> envMaps_;
  GLuint envDepth_ = 0, envFbo_ = 0;
  GLuint baseProgram_ = 0, depthProgram_ = 0, compositeProgram_ = 0, curvedProgram_ = 0;
  GLuint baseFbo_ = 0, reflFbo_ = 0, baseTex_ = 0, baseKsTex_ = 0, reflTex_ = 0, depthStencil_ = 0;
  int fbW_ = 0, fbH_ = 0;
  GLint callerFbo_ = 0;
  bool callerScissor_ = false;
};

}  // namespace glcave::vlf
