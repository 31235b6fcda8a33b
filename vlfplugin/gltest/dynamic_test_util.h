// Shared by the dynamic-object GL tests: a headless context drawing as glcave-host does (the VLF
// with GlVlfRenderer::draw into a caller's framebuffer, then the dynamic passes into the same
// framebuffer), tiny scenes, sRGB decoding and pixel lookups.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "vlfplugin/bake.h"
#include "vlfplugin/dynamic_gl.h"
#include "vlfplugin/dynamic_reflection.h"
#include "vlfplugin/dynamic_shadow.h"
#include "vlfplugin/render_gl.h"
#include "vlfplugin/test_scenes.h"

namespace glcave::vlf::testing {

inline float srgbDecode(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

struct Rig {
  std::unique_ptr<HeadlessGl> ctx;
  std::unique_ptr<GlVlfRenderer> vlf;
  std::unique_ptr<DynamicScene> dyn;
  std::unique_ptr<DynamicShadows> shadows;
  std::unique_ptr<DynamicReflections> reflections;
  FloatTarget target;

  // Returns an empty string on success, else why.
  std::string init(const VlfData& d, int w, int h, const DynamicShadowOptions& so = {}) {
    std::string e;
    ctx = HeadlessGl::create(&e);
    if (!ctx) return e;
    vlf = GlVlfRenderer::createInCurrentContext(d, &HeadlessGl::loader, &e);
    if (!vlf) return e;
    dyn = DynamicScene::createInCurrentContext(d, &HeadlessGl::loader, &e);
    if (!dyn) return e;
    if (!d.emitters.empty()) {
      shadows = DynamicShadows::create(*dyn, so, &e);
      if (!shadows) return e;
    }
    reflections = DynamicReflections::create(*dyn, {}, &e);
    if (!reflections) return e;
    if (!target.create(dyn->gl(), w, h, &e)) return e;
    return "";
  }
  ~Rig() {
    if (dyn) target.destroy(dyn->gl());
    reflections.reset();
    shadows.reset();
    dyn.reset();
    vlf.reset();
  }
  void clear() {
    DynGl& g = dyn->gl();
    g.BindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    g.Viewport(0, 0, target.width, target.height);
    const float black[4] = {0, 0, 0, 1};
    g.ClearBufferfv(GL_COLOR, 0, black);
    g.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
  }
  // One frame as a host draws it: the VLF, the objects drawn directly, their shadows, their
  // reflections. The framebuffer's raw (sRGB-coded) values.
  RgbImage frame(const DynamicView& v, bool shadow, bool reflect) {
    std::string e;
    clear();
    EXPECT_TRUE(vlf->draw(v.camera, v.nearPlane, v.farPlane, &e)) << e;
    EXPECT_TRUE(dyn->drawDirect(v, &e)) << e;
    if (shadow) {
      EXPECT_TRUE(shadows->renderShadowMaps(&e)) << e;
      EXPECT_TRUE(shadows->drawDarkening(v, &e)) << e;
    }
    if (reflect) {
      EXPECT_TRUE(reflections->draw(v, &e)) << e;
    }
    return target.read(dyn->gl());
  }
  // The PCSS visibility of emitter 0 on the static surfaces (linear, no VLF).
  RgbImage visibility(const DynamicView& v) {
    std::string e;
    clear();
    EXPECT_TRUE(vlf->draw(v.camera, v.nearPlane, v.farPlane, &e)) << e;  // the depth
    EXPECT_TRUE(shadows->renderShadowMaps(&e)) << e;
    EXPECT_TRUE(shadows->drawVisibility(v, 0, &e)) << e;
    return target.read(dyn->gl());
  }
};

// Pixel (column, row from the top) of a world point under a camera; false behind the eye.
inline bool project(const Camera& c, const glm::dvec3& p, double* x, double* y) {
  const glm::dvec3 f = glm::normalize(c.target - c.eye);
  const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
  const glm::dvec3 u = glm::cross(r, f);
  const glm::dvec3 d = p - c.eye;
  const double z = glm::dot(d, f);
  if (z <= 0) return false;
  const double t = std::tan(glm::radians(c.fovDegrees) / 2.0);
  const double aspect = double(c.width) / double(c.height);
  const double sx = glm::dot(d, r) / z / (t * aspect), sy = glm::dot(d, u) / z / t;
  *x = (sx + 1.0) * 0.5 * c.width;  // pixel centres at +0.5, as Camera::ray
  *y = (1.0 - sy) * 0.5 * c.height;
  return true;
}

}  // namespace glcave::vlf::testing
