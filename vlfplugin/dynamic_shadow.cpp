#include "vlfplugin/dynamic_shadow.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace glcave::vlf {
namespace {

constexpr int kMaxLights = 8;  // the uniform arrays of the receiver shader

// Receivers: PCSS per emitter, then the darkening of its direct light (docs/vlf-dynamic.md).
const char* kReceiverFragment = R"(
in vec3 worldPos;
in vec2 vBary;
flat in uint vTri;
in vec4 vClip;
uniform sampler2DArray shadowMaps;  // R32F: linear depth along the emitter's axis; 1e30 = none
uniform sampler2D previous;         // the caller's colour under the viewport, copied before
uniform int emitterCount;
uniform mat4 lightView[8];
uniform vec4 lightFrustum[8];       // l, r, b, t on the near plane
uniform float lightNear[8];
uniform vec2 lightSize[8];          // the emitter's extents along the map's x and y (metres)
uniform vec3 lightKe[8];
uniform int lightGroup[8];
uniform int lightActive[8];
uniform int blockerSamples, pcfSamples;
uniform int mode;                   // 0: darken; 1: write V of emitter visibilityOf
uniform int visibilityOf;
layout(location = 0) out vec4 color;

// Per-pixel, per-tap jitter: an integer hash (PCG-style permutation of three words).
vec2 jitter(uvec3 v) {
  v = v * 1664525u + 1013904223u;
  v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
  v ^= v >> 16u;
  v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
  return vec2(v.xy >> 8u) * (1.0 / 16777216.0);
}
bool blocked(int e, vec2 uv, float zR, ivec2 size, out float z) {
  z = 0.0;
  if (uv.x < 0.0 || uv.y < 0.0 || uv.x >= 1.0 || uv.y >= 1.0) return false;
  z = texelFetch(shadowMaps, ivec3(ivec2(uv * vec2(size)), e), 0).r;
  return z < zR * (1.0 - 1e-4);  // only dynamic objects are in the map: no self-shadowing bias
}
float visibility(int e, vec3 p) {
  if (lightActive[e] == 0) return 1.0;
  vec3 q = (lightView[e] * vec4(p, 1.0)).xyz;
  float zR = -q.z, n = lightNear[e];
  if (zR <= n) return 1.0;  // nearer the emitter than any blocker
  vec4 f = lightFrustum[e];
  vec2 W = vec2(f.y - f.x, f.w - f.z);
  vec2 uv = (q.xy * (n / zR) - f.xz) / W;
  ivec2 size = textureSize(shadowMaps, 0).xy;
  // Blocker search: the emitter's rectangle seen from p, where it crosses the near plane
  // (size x (zR - n) / zR), sampled on a regular grid; the mean linear depth of the blockers.
  vec2 search = lightSize[e] * ((zR - n) / zR) / W;
  // The map is fitted around the casters: a search rectangle off it meets no blocker.
  if (any(greaterThan(abs(uv - 0.5), 0.5 + 0.5 * search))) return 1.0;
  float sum = 0.0, z;
  int count = 0;
  for (int j = 0; j < blockerSamples; ++j)
    for (int i = 0; i < blockerSamples; ++i) {
      vec2 s = uv + ((vec2(i, j) + 0.5) / float(blockerSamples) - 0.5) * search;
      if (blocked(e, s, zR, size, z)) { sum += z; ++count; }
    }
  if (count == 0) return 1.0;
  float zB = sum / float(count);
  // Penumbra at the receiver w = size (zR - zB) / zB, on the near plane x n / zR: the region
  // of blocker depth zB that hides part of the emitter from p. PCF over it, one jittered tap
  // per cell of a pcfSamples^2 grid: a box kernel (the rectangle of the emitter), so a straight
  // edge gives the rectangle light's linear ramp.
  vec2 filt = max(lightSize[e] * (n * (zR - zB) / (zR * zB)) / W, 1.0 / vec2(size));
  int hidden = 0;
  uvec2 px = uvec2(gl_FragCoord.xy);
  for (int j = 0; j < pcfSamples; ++j)
    for (int i = 0; i < pcfSamples; ++i) {
      vec2 r = jitter(uvec3(px, uint(e * 4096 + j * 64 + i)));
      vec2 s = uv + ((vec2(i, j) + r) / float(pcfSamples) - 0.5) * filt;
      if (blocked(e, s, zR, size, z)) ++hidden;
    }
  return 1.0 - float(hidden) / float(pcfSamples * pcfSamples);
}
void main() {
  uvec4 info = triFetch(vTri);
  uint side = gl_FrontFacing ? 0u : 1u;
  uint texel = texelOf(info, vBary);
  if (mode == 1) {
    color = vec4(vec3(visibility(visibilityOf, worldPos)), 1.0);
    return;
  }
  vec3 dark = vec3(0.0);
  for (int e = 0; e < emitterCount; ++e) {
    float F = factorFetch(lightGroup[e], texel, side);  // static visibility x geometry
    if (F <= 0.0) continue;                              // in static shadow: never darker
    float v = visibility(e, worldPos);
    dark += lightKe[e] * (F * (1.0 - v));
  }
  dark *= albedoFetch(info, texel) / kPi;
  if (max(dark.r, max(dark.g, dark.b)) <= 0.0) discard;  // the pixel stays exactly as it was
  ivec2 at = viewportTexel(vClip, textureSize(previous, 0));
  vec3 old = decodeRadiance(texelFetch(previous, at, 0).rgb);
  color = vec4(encodeRadiance(max(old - dark, vec3(0.0))), 1.0);
}
)";

}  // namespace

std::vector<ShadowEmitter> shadowEmitters(const VlfData& d) {
  std::vector<ShadowEmitter> out;
  const Scene& s = d.scene;
  for (uint32_t g = 0; g < d.emitters.surfaces.size(); ++g) {
    ShadowEmitter e;
    e.group = g;
    e.surface = d.emitters.surfaces[g];
    e.ke = s.materials[s.surfaces[e.surface].material].ke;
    glm::dvec3 c(0.0), n(0.0);
    std::vector<glm::dvec3> pts;
    for (const Triangle& t : s.triangles) {
      if (t.surface != e.surface) continue;
      const double a = t.area();
      c += a * (glm::dvec3(t.p[0]) + glm::dvec3(t.p[1]) + glm::dvec3(t.p[2])) / 3.0;
      n += a * glm::dvec3(t.normal());
      e.area += a;
      for (const Point3f& p : t.p) pts.push_back(glm::dvec3(p));
    }
    if (e.area <= 0.0 || glm::length(n) <= 0.0) continue;
    c /= e.area;
    n = glm::normalize(n);
    // The bounding rectangle of least area over the edge directions (rotating calipers over
    // the edges is exact for convex polygons; a square's sides, not its diagonal).
    double best = 1e300;
    for (size_t k = 0; k < pts.size(); ++k) {
      glm::dvec3 u = pts[(k / 3) * 3 + (k + 1) % 3] - pts[k];
      u -= glm::dot(u, n) * n;
      if (glm::length(u) <= 0.0) continue;
      u = glm::normalize(u);
      const glm::dvec3 v = glm::cross(n, u);
      double lu = 1e300, hu = -1e300, lv = 1e300, hv = -1e300;
      for (const glm::dvec3& p : pts) {
        const double a = glm::dot(p - c, u), b = glm::dot(p - c, v);
        lu = std::min(lu, a), hu = std::max(hu, a), lv = std::min(lv, b), hv = std::max(hv, b);
      }
      const double area = (hu - lu) * (hv - lv);
      if (area < best * (1.0 - 1e-9)) {
        best = area;
        e.axisU = glm::vec3(u);
        e.axisV = glm::vec3(v);
        e.size = glm::vec2(float(hu - lu), float(hv - lv));
      }
    }
    e.centre = glm::vec3(c);
    e.normal = glm::vec3(n);
    out.push_back(e);
  }
  // Most powerful first (Ke summed over channels x area).
  std::stable_sort(out.begin(), out.end(), [](const ShadowEmitter& a, const ShadowEmitter& b) {
    return (a.ke.x + a.ke.y + a.ke.z) * a.area > (b.ke.x + b.ke.y + b.ke.z) * b.area;
  });
  return out;
}

std::unique_ptr<DynamicShadows> DynamicShadows::create(DynamicScene& scene,
                                                       const DynamicShadowOptions& o,
                                                       std::string* error) {
  std::unique_ptr<DynamicShadows> r(new DynamicShadows(scene));
  r->options_ = o;
  r->options_.maxEmitters = std::clamp(o.maxEmitters, 1, kMaxLights);
  r->options_.mapSize = std::clamp(o.mapSize, 16, 8192);
  r->options_.blockerSamples = std::clamp(o.blockerSamples, 1, 32);
  r->options_.pcfSamples = std::clamp(o.pcfSamples, 1, 32);
  if (scene.data().emitters.empty()) {
    *error =
        "dynamic shadows: the VLF has no emitter visibility (bake it with "
        "--emitter-visibility)";
    return nullptr;
  }
  r->emitters_ = shadowEmitters(scene.data());
  if (r->emitters_.size() > size_t(r->options_.maxEmitters))
    r->emitters_.resize(size_t(r->options_.maxEmitters));
  if (r->emitters_.empty()) {
    *error = "dynamic shadows: no emitter with an area";
    return nullptr;
  }
  r->lights_.resize(r->emitters_.size());
  DynGl& g = scene.gl();
  const auto saved = scene.saveState();
  r->receiverProgram_ =
      g.program(kDynStaticVertex, std::string(kDynStaticCommon) + kReceiverFragment, error);
  bool ok = r->receiverProgram_ != 0;
  if (ok) {
    const int N = r->options_.mapSize, L = int(r->emitters_.size());
    g.GenTextures(1, &r->mapArray_);
    g.BindTexture(GL_TEXTURE_2D_ARRAY, r->mapArray_);
    g.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    g.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    g.TexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_R32F, N, N, L, 0, GL_RED, GL_FLOAT, nullptr);
    g.GenRenderbuffers(1, &r->mapDepth_);
    g.BindRenderbuffer(GL_RENDERBUFFER, r->mapDepth_);
    g.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, N, N);
    g.GenFramebuffers(1, &r->mapFbo_);
    g.BindFramebuffer(GL_FRAMEBUFFER, r->mapFbo_);
    g.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, r->mapArray_, 0, 0);
    g.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->mapDepth_);
    if (g.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      *error = "gl: shadow map framebuffer incomplete";
      ok = false;
    }
    if (ok && g.GetError() != GL_NO_ERROR) {
      *error = "gl: error while creating the shadow maps";
      ok = false;
    }
  }
  scene.restoreState(*saved);
  if (!ok) return nullptr;
  return r;
}

DynamicShadows::~DynamicShadows() {
  DynGl& g = scene_.gl();
  g.DeleteTextures(1, &mapArray_);
  g.DeleteTextures(1, &copyTex_);
  g.DeleteRenderbuffers(1, &mapDepth_);
  g.DeleteFramebuffers(1, &mapFbo_);
  g.DeleteFramebuffers(1, &copyFbo_);
  if (receiverProgram_) g.DeleteProgram(receiverProgram_);
}

bool DynamicShadows::renderShadowMaps(std::string* error) {
  DynGl& g = scene_.gl();
  const std::vector<glm::vec3> corners =
      scene_.worldCorners([](const DynamicObjectDesc& d) { return d.castsShadow; });
  const float diag = std::max(1e-6f, scene_.data().scene.bounds.diagonal());
  const auto saved = scene_.saveState();
  const int N = options_.mapSize;
  g.BindFramebuffer(GL_FRAMEBUFFER, mapFbo_);
  g.Viewport(0, 0, N, N);
  g.Disable(GL_SCISSOR_TEST);
  g.Disable(GL_STENCIL_TEST);
  g.Disable(GL_BLEND);
  g.Disable(GL_CULL_FACE);
  g.Disable(GL_POLYGON_OFFSET_FILL);
  g.Disable(GL_CLIP_DISTANCE0);
  g.Enable(GL_DEPTH_TEST);
  g.DepthFunc(GL_LESS);
  g.DepthMask(GL_TRUE);
  g.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  const GLuint p = scene_.objectProgram();
  g.UseProgram(p);
  g.Uniform1i(g.GetUniformLocation(p, "mode"), 2);
  g.Uniform1i(g.GetUniformLocation(p, "lightPass"), 1);  // lightClip, not viewProjection
  g.Uniform4f(g.GetUniformLocation(p, "clipPlane"), 0.0f, 0.0f, 0.0f, 1.0f);  // never clipped
  const glm::mat4 identity(1.0f);
  g.UniformMatrix4fv(g.GetUniformLocation(p, "worldTransform"), 1, GL_FALSE,
                     glm::value_ptr(identity));
  const float tanMax = std::tan(glm::radians(80.0f));  // half-angle limit of a light frustum
  for (size_t k = 0; k < emitters_.size(); ++k) {
    const ShadowEmitter& e = emitters_[k];
    Light& l = lights_[k];
    // Light space: x = -axisU, y = axisV, looking along the emitter's normal.
    l.view = glm::lookAt(e.centre, e.centre + e.normal, e.axisV);
    l.active = false;
    const float minDepth = 1e-4f * diag;
    float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f}, zMin = 1e30f, zMax = 0.0f;
    for (const glm::vec3& c : corners) {
      const glm::vec3 q(l.view * glm::vec4(c, 1.0f));
      const float depth = std::max(-q.z, minDepth);
      for (int a = 0; a < 2; ++a) {
        const float t = std::clamp(q[a] / depth, -tanMax, tanMax);
        lo[a] = std::min(lo[a], t), hi[a] = std::max(hi[a], t);
      }
      zMin = std::min(zMin, depth), zMax = std::max(zMax, -q.z);
    }
    const float clear[4] = {1e30f, 0, 0, 0};
    g.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, mapArray_, 0, GLint(k));
    g.ClearBufferfv(GL_COLOR, 0, clear);
    g.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
    if (corners.empty() || zMax <= minDepth) continue;  // nothing in front of this emitter
    l.nearPlane = std::max(minDepth, 0.9f * zMin);
    const float farPlane = 1.1f * zMax + minDepth;
    // Two texels of margin: the border texels stay empty, a tap beyond the map reads no blocker.
    for (int a = 0; a < 2; ++a) {
      const float m = (hi[a] - lo[a]) * 2.0f / float(N) + 1e-6f;
      lo[a] -= m, hi[a] += m;
    }
    l.frustum = glm::vec4(lo[0], hi[0], lo[1], hi[1]) * l.nearPlane;
    l.projection =
        glm::frustum(l.frustum.x, l.frustum.y, l.frustum.z, l.frustum.w, l.nearPlane, farPlane);
    l.active = true;
    const glm::mat4 vp = l.projection * l.view;
    g.UniformMatrix4fv(g.GetUniformLocation(p, "lightClip"), 1, GL_FALSE, glm::value_ptr(vp));
    g.UniformMatrix4fv(g.GetUniformLocation(p, "lightView"), 1, GL_FALSE, glm::value_ptr(l.view));
    for (const auto& o : scene_.gpuObjects())
      if (o.desc.castsShadow) scene_.drawObject(o, p);
  }
  g.Uniform1i(g.GetUniformLocation(p, "lightPass"), 0);  // the camera passes' default
  const bool ok = g.GetError() == GL_NO_ERROR;
  if (!ok) *error = "gl: error while rendering the shadow maps";
  scene_.restoreState(*saved);
  return ok;
}

bool DynamicShadows::drawDarkening(const DynamicView& view, std::string* error) {
  return receivers(view, 0, 0, error);
}

bool DynamicShadows::drawVisibility(const DynamicView& view, int index, std::string* error) {
  if (index < 0 || size_t(index) >= emitters_.size()) {
    *error = "dynamic shadows: no emitter " + std::to_string(index);
    return false;
  }
  return receivers(view, 1, index, error);
}

bool DynamicShadows::receivers(const DynamicView& view, int mode, int index, std::string* error) {
  DynGl& g = scene_.gl();
  bool anyActive = false;
  for (const Light& l : lights_) anyActive = anyActive || l.active;
  if (mode == 0 && !anyActive) return true;  // nothing casts a shadow: nothing to darken
  const auto s = scene_.saveState();
  GLint vp[4];
  g.GetIntegerv(GL_VIEWPORT, vp);
  GLint drawFbo = 0;
  g.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &drawFbo);
  Camera cam = view.camera;
  cam.width = vp[2];
  cam.height = vp[3];
  if (cam.width < 1 || cam.height < 1) {
    *error = "dynamic shadows: the viewport is empty";
    scene_.restoreState(*s);
    return false;
  }
  g.Disable(GL_SCISSOR_TEST);
  if (mode == 0) {
    // A copy of the caller's colour under the viewport: the pass rewrites pixels from it.
    if (copyW_ != vp[2] || copyH_ != vp[3]) {
      if (copyTex_) g.DeleteTextures(1, &copyTex_);
      if (!copyFbo_) g.GenFramebuffers(1, &copyFbo_);
      copyTex_ = g.texture(GL_RGBA32F, vp[2], vp[3], GL_RGBA, GL_FLOAT, nullptr);
      g.BindFramebuffer(GL_FRAMEBUFFER, copyFbo_);
      g.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, copyTex_, 0);
      copyW_ = vp[2], copyH_ = vp[3];
    }
    g.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(drawFbo));
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, copyFbo_);
    g.BlitFramebuffer(vp[0], vp[1], vp[0] + vp[2], vp[1] + vp[3], 0, 0, vp[2], vp[3],
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(drawFbo));
    g.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(s->readFbo));
  }
  g.Viewport(vp[0], vp[1], vp[2], vp[3]);
  if (s->scissor) g.Enable(GL_SCISSOR_TEST);
  g.Enable(GL_DEPTH_TEST);
  g.DepthFunc(GL_LEQUAL);
  g.DepthMask(GL_FALSE);
  g.Enable(GL_POLYGON_OFFSET_FILL);
  g.PolygonOffset(-1.0f, -8.0f);  // the caller's depth of the same surface passes
  g.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  g.Disable(GL_STENCIL_TEST);
  g.Disable(GL_BLEND);
  g.Disable(GL_CULL_FACE);  // both sides of a surface are lit
  g.Disable(GL_CLIP_DISTANCE0);
  g.FrontFace(GL_CCW);  // gl_FrontFacing = the triangle's front side (side 0)
  const GLuint p = receiverProgram_;
  g.UseProgram(p);
  scene_.bindStatic(p, 0);
  g.bindTexture(p, "shadowMaps", 4, GL_TEXTURE_2D_ARRAY, mapArray_);
  g.bindTexture(p, "previous", 5, GL_TEXTURE_2D, copyTex_);
  const glm::mat4 vpm = cam.viewProjection(view.nearPlane, view.farPlane), identity(1.0f);
  g.UniformMatrix4fv(g.GetUniformLocation(p, "viewProjection"), 1, GL_FALSE, glm::value_ptr(vpm));
  g.UniformMatrix4fv(g.GetUniformLocation(p, "worldTransform"), 1, GL_FALSE,
                     glm::value_ptr(identity));
  g.Uniform4f(g.GetUniformLocation(p, "clipPlane"), 0.0f, 0.0f, 0.0f, 1.0f);
  g.Uniform1i(g.GetUniformLocation(p, "srgbCoded"),
              view.encoding == FramebufferEncoding::Srgb ? 1 : 0);
  const int n = int(emitters_.size());
  g.Uniform1i(g.GetUniformLocation(p, "emitterCount"), n);
  g.Uniform1i(g.GetUniformLocation(p, "blockerSamples"), options_.blockerSamples);
  g.Uniform1i(g.GetUniformLocation(p, "pcfSamples"), options_.pcfSamples);
  g.Uniform1i(g.GetUniformLocation(p, "mode"), mode);
  g.Uniform1i(g.GetUniformLocation(p, "visibilityOf"), index);
  const size_t un = static_cast<size_t>(n);
  std::vector<float> views(16 * un), fr(4 * un), nearP(un), size(2 * un), ke(3 * un);
  std::vector<GLint> group(un), active(un);
  for (int k = 0; k < n; ++k) {
    const Light& l = lights_[size_t(k)];
    const ShadowEmitter& e = emitters_[size_t(k)];
    std::copy(glm::value_ptr(l.view), glm::value_ptr(l.view) + 16, views.begin() + 16 * k);
    for (int c = 0; c < 4; ++c) fr[4 * size_t(k) + size_t(c)] = l.frustum[c];
    nearP[size_t(k)] = l.nearPlane;
    size[2 * size_t(k)] = e.size.x;
    size[2 * size_t(k) + 1] = e.size.y;
    for (int c = 0; c < 3; ++c) ke[3 * size_t(k) + size_t(c)] = e.ke[c];
    group[size_t(k)] = GLint(e.group);
    active[size_t(k)] = l.active ? 1 : 0;
  }
  g.UniformMatrix4fv(g.GetUniformLocation(p, "lightView"), n, GL_FALSE, views.data());
  g.Uniform4fv(g.GetUniformLocation(p, "lightFrustum"), n, fr.data());
  for (int k = 0; k < n; ++k) {
    const std::string i = "[" + std::to_string(k) + "]";
    g.Uniform1f(g.GetUniformLocation(p, ("lightNear" + i).c_str()), nearP[size_t(k)]);
  }
  g.Uniform2fv(g.GetUniformLocation(p, "lightSize"), n, size.data());
  g.Uniform3fv(g.GetUniformLocation(p, "lightKe"), n, ke.data());
  g.Uniform1iv(g.GetUniformLocation(p, "lightGroup"), n, group.data());
  g.Uniform1iv(g.GetUniformLocation(p, "lightActive"), n, active.data());
  g.BindVertexArray(scene_.staticVao());
  g.DrawArrays(GL_TRIANGLES, 0, GLsizei(3 * scene_.data().scene.triangles.size()));
  const bool ok = g.GetError() == GL_NO_ERROR;
  if (!ok) *error = "gl: error while drawing the dynamic shadows";
  scene_.restoreState(*s);
  return ok;
}

}  // namespace glcave::vlf
