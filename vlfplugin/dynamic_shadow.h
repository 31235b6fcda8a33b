// Soft shadows of dynamic objects in a VLF-lit scene (docs/vlf-dynamic.md): a shadow map per
// shadow-casting emitter (each emissive surface of the VLF with baked static visibility: an area
// light with its real size), rendered with the dynamic objects only, storing linear depth along
// the emitter's axis; percentage-closer soft shadows (PCSS, Fernando 2005): a blocker search in
// that linear depth over the emitter's rectangle seen from the receiver, the penumbra width
// w = light size x (d_receiver - d_blocker) / d_blocker, then PCF over that width on a jittered
// (stratified) grid. The visibility V of each emitter then darkens only that emitter's direct
// light, as the bake stored it with static occlusion:
//   L' = L - Kd / pi * sum_e Ke_e * factor_e(texel, side) * (1 - V_e)
// so a point in static shadow (factor 0) is never darkened again, and indirect light stays.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vlfplugin/dynamic_gl.h"

namespace glcave::vlf {

// An emitter group of the VLF as an area light.
struct ShadowEmitter {
  uint32_t group = 0;                                // index into VlfData::emitters
  uint32_t surface = 0;                              // its emissive surface
  glm::vec3 centre{0.0f}, normal{0.0f, 0.0f, 1.0f};  // area-weighted; emits along +normal
  // In-plane axes of the emitter's bounding rectangle of least area over its edge directions;
  // size = its extents along them (metres): the PCSS light size on each shadow-map axis.
  glm::vec3 axisU{1.0f, 0.0f, 0.0f}, axisV{0.0f, 1.0f, 0.0f};
  glm::vec2 size{0.0f};
  glm::vec3 ke{0.0f};
  double area = 0.0;
};
// The VLF's emitter groups with static visibility (none without BakeOptions::emitterVisibility).
std::vector<ShadowEmitter> shadowEmitters(const VlfData& data);

struct DynamicShadowOptions {
  int mapSize = 512;       // shadow map texels per side, per emitter
  int blockerSamples = 6;  // blocker search: a regular blockerSamples^2 grid
  int pcfSamples = 8;      // PCF: pcfSamples^2 taps, one per cell of a jittered grid
  int maxEmitters = 8;     // the most powerful emitters are shadow-mapped, the rest not
};

class DynamicShadows {
 public:
  // nullptr with a one-line *error (no emitter visibility in the VLF, GLSL, GL).
  static std::unique_ptr<DynamicShadows> create(DynamicScene& scene,
                                                const DynamicShadowOptions& options,
                                                std::string* error);
  ~DynamicShadows();
  // Pass 1: one shadow map per emitter with the objects that cast shadows (castsShadow), the
  // light frustum fitted around them. State of the caller put back.
  bool renderShadowMaps(std::string* error);
  // Pass 2: the receivers: every static triangle, depth-tested (GL_LEQUAL, a small polygon
  // offset) against the caller's depth; where the dynamic objects block some of an emitter's
  // light, the pixel (decoded, the darkening subtracted, encoded again) is rewritten from a copy
  // of the bound framebuffer's colour; elsewhere nothing is written.
  bool drawDarkening(const DynamicView& view, std::string* error);
  // The PCSS visibility V of emitter `index` (of emitters()) as linear grey on every static
  // surface pixel (tests and pictures).
  bool drawVisibility(const DynamicView& view, int index, std::string* error);
  const std::vector<ShadowEmitter>& emitters() const { return emitters_; }

 private:
  DynamicShadows(DynamicScene& s) : scene_(s) {}
  bool receivers(const DynamicView& view, int mode, int index, std::string* error);
  DynamicScene& scene_;
  DynamicShadowOptions options_;
  std::vector<ShadowEmitter> emitters_;
  struct Light {
    glm::mat4 view{1.0f}, projection{1.0f};
    glm::vec4 frustum{-1, 1, -1, 1};  // l, r, b, t on the near plane
    float nearPlane = 1.0f;
    bool active = false;
  };
  std::vector<Light> lights_;
  GLuint mapArray_ = 0, mapDepth_ = 0, mapFbo_ = 0;
  GLuint receiverProgram_ = 0;
  GLuint copyTex_ = 0, copyFbo_ = 0;
  int copyW_ = 0, copyH_ = 0;
};

}  // namespace glcave::vlf
