#include "vlfplugin/dynamic_reflection.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace glcave::vlf {
namespace {

// (a) the mirror's diffuse part, Le + Kd E / pi, and its specular reflectance Ks, of the texel
// under each mirror pixel (a textured metal's Ks per texel).
const char* kBaseFragment = R"(
in vec3 worldPos;
in vec2 vBary;
flat in uint vTri;
layout(location = 0) out vec4 color;
layout(location = 1) out vec4 specular;
void main() {
  uvec4 info = triFetch(vTri);
  uint side = gl_FrontFacing ? 0u : 1u;
  uint texel = texelOf(info, vBary);
  color = vec4(diffuseRadiance(info, texel, side), 0.0);
  specular = vec4(specularFetch(info, texel), 0.0);
}
)";

const char* kDepthFragment = R"(
layout(location = 0) out vec4 color;
void main() { color = vec4(0.0); }
)";

// (c) on the mirror's triangles in the caller's framebuffer: the reflection where one was drawn.
const char* kCompositeFragment = R"(
uniform sampler2D reflection;  // rgb: the mirror pixel's radiance, a: an object is reflected
in vec4 vClip;
layout(location = 0) out vec4 color;
void main() {
  vec4 r = texelFetch(reflection, viewportTexel(vClip, textureSize(reflection, 0)), 0);
  if (r.a == 0.0) discard;
  color = vec4(encodeRadiance(r.rgb), 1.0);
}
)";

const char* kCurvedVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec2 bary;
layout(location = 2) in uint tri;
layout(location = 3) in vec3 normal;
uniform mat4 viewProjection;
out vec3 worldPos;
out vec2 vBary;
out vec3 vNormal;
flat out uint vTri;
flat out vec3 vEye;
void main() {
  worldPos = position;
  vBary = bary;
  vTri = tri;
  vNormal = normal;
  gl_Position = viewProjection * vec4(position, 1.0);
  // The eye from the camera matrix (the point it maps to x = y = w = 0), not from a uniform of
  // its own: a CAVE wall replaces viewProjection by its eye's, and the eye must follow.
  vec4 e = inverse(viewProjection) * vec4(0.0, 0.0, 1.0, 0.0);
  vEye = e.xyz / e.w;
}
)";

// A curved mirror: the environment map of the dynamic objects by the reflected view vector.
const char* kCurvedFragment = R"(
in vec3 worldPos;
in vec2 vBary;
in vec3 vNormal;
flat in uint vTri;
flat in vec3 vEye;
uniform samplerCube environment;  // rgb: object radiance, a: coverage
layout(location = 0) out vec4 color;
void main() {
  vec3 n = normalize(vNormal), v = normalize(worldPos - vEye);
  if (dot(n, v) > 0.0) n = -n;
  vec4 c = texture(environment, reflect(v, n));
  if (c.a < 0.5) discard;
  uvec4 info = triFetch(vTri);
  uint side = gl_FrontFacing ? 0u : 1u;
  uint texel = texelOf(info, vBary);
  vec3 base = diffuseRadiance(info, texel, side);
  color = vec4(encodeRadiance(base + specularFetch(info, texel) * c.rgb), 1.0);
}
)";

struct Vertex {
  float p[3];
  float b[2];
  uint32_t tri;
  float n[3];
};

}  // namespace

glm::mat4 MirrorPlane::reflection() const {
  glm::mat4 m(1.0f);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] -= 2.0f * normal[r] * normal[c];
  for (int r = 0; r < 3; ++r) m[3][r] = 2.0f * offset * normal[r];
  return m;
}

void findMirrors(const Scene& s, std::vector<MirrorPlane>* planes,
                 std::vector<CurvedMirror>* curved) {
  std::map<uint32_t, std::vector<uint32_t>> bySurface;
  for (uint32_t t = 0; t < s.triangles.size(); ++t)
    if (s.materialOf(s.triangles[t]).mirror()) bySurface[s.triangles[t].surface].push_back(t);
  const double tol = 1e-5 * double(s.bounds.diagonal());
  for (const auto& [surface, tris] : bySurface) {
    const Triangle& first = s.triangles[tris[0]];
    const glm::dvec3 n(first.normal());
    const double d = glm::dot(n, glm::dvec3(first.p[0]));
    bool planar = true;
    for (uint32_t t : tris) {
      const glm::dvec3 m(s.triangles[t].normal());
      if (std::abs(glm::dot(m, n)) < std::cos(1e-3)) planar = false;
      for (const Point3f& p : s.triangles[t].p)
        if (std::abs(glm::dot(n, glm::dvec3(p)) - d) > tol) planar = false;
    }
    const Color3f ks = s.materials[s.surfaces[surface].material].ks;
    if (planar) {
      MirrorPlane m;
      m.surface = surface;
      m.normal = glm::vec3(n);
      m.offset = float(d);
      m.ks = ks;
      m.triangles = tris;
      planes->push_back(m);
    } else {
      CurvedMirror c;
      c.surface = surface;
      c.ks = ks;
      c.triangles = tris;
      glm::dvec3 sum(0.0);
      double area = 0.0;
      for (uint32_t t : tris) {
        const Triangle& tr = s.triangles[t];
        sum += double(tr.area()) *
               (glm::dvec3(tr.p[0]) + glm::dvec3(tr.p[1]) + glm::dvec3(tr.p[2])) / 3.0;
        area += tr.area();
      }
      c.centre = glm::vec3(sum / area);
      curved->push_back(c);
    }
  }
}

std::unique_ptr<DynamicReflections> DynamicReflections::create(DynamicScene& scene,
                                                               const DynamicReflectionOptions& o,
                                                               std::string* error) {
  std::unique_ptr<DynamicReflections> r(new DynamicReflections(scene));
  r->options_ = o;
  r->options_.envMapSize = std::clamp(o.envMapSize, 8, 2048);
  const Scene& sc = scene.data().scene;
  findMirrors(sc, &r->planes_, &r->curved_);
  DynGl& g = scene.gl();
  const auto saved = scene.saveState();
  const std::string common = kDynStaticCommon;
  bool ok =
      (r->baseProgram_ = g.program(kDynStaticVertex, common + kBaseFragment, error)) &&
      (r->depthProgram_ = g.program(kDynStaticVertex, kDepthFragment, error)) &&
      (r->compositeProgram_ = g.program(kDynStaticVertex, common + kCompositeFragment, error)) &&
      (r->curvedProgram_ = g.program(kCurvedVertex, common + kCurvedFragment, error));
  auto upload = [&](const std::vector<uint32_t>& tris, bool smooth) {
    // Smoothed normals of a curved surface: area-weighted face normals summed per position.
    std::map<std::tuple<float, float, float>, glm::dvec3> acc;
    if (smooth)
      for (uint32_t t : tris)
        for (const Point3f& p : sc.triangles[t].p)
          acc[{p.x, p.y, p.z}] +=
              double(sc.triangles[t].area()) * glm::dvec3(sc.triangles[t].normal());
    std::vector<Vertex> v;
    const float bb[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    for (uint32_t t : tris)
      for (int k = 0; k < 3; ++k) {
        const Point3f& p = sc.triangles[t].p[k];
        glm::vec3 n = sc.triangles[t].normal();
        if (smooth) n = glm::vec3(glm::normalize(acc[{p.x, p.y, p.z}]));
        v.push_back({{p.x, p.y, p.z}, {bb[k][0], bb[k][1]}, t, {n.x, n.y, n.z}});
      }
    Mesh m;
    g.GenVertexArrays(1, &m.vao);
    g.BindVertexArray(m.vao);
    g.GenBuffers(1, &m.vbo);
    g.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
    g.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
    g.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
    g.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                          reinterpret_cast<void*>(offsetof(Vertex, b)));
    g.VertexAttribIPointer(2, 1, GL_UNSIGNED_INT, sizeof(Vertex),
                           reinterpret_cast<void*>(offsetof(Vertex, tri)));
    g.VertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                          reinterpret_cast<void*>(offsetof(Vertex, n)));
    for (GLuint a = 0; a < 4; ++a) g.EnableVertexAttribArray(a);
    m.vertices = GLsizei(v.size());
    return m;
  };
  if (ok) {
    for (const MirrorPlane& p : r->planes_) r->planeMeshes_.push_back(upload(p.triangles, false));
    for (const CurvedMirror& c : r->curved_) r->curvedMeshes_.push_back(upload(c.triangles, true));
    const int E = r->options_.envMapSize;
    for (size_t k = 0; k < r->curved_.size(); ++k) {
      GLuint t = 0;
      g.GenTextures(1, &t);
      g.BindTexture(GL_TEXTURE_CUBE_MAP, t);
      g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
      for (int f = 0; f < 6; ++f)
        g.TexImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), 0, GL_RGBA32F, E, E, 0, GL_RGBA,
                     GL_FLOAT, nullptr);
      r->envMaps_.push_back(t);
    }
    if (!r->curved_.empty()) {
      g.GenRenderbuffers(1, &r->envDepth_);
      g.BindRenderbuffer(GL_RENDERBUFFER, r->envDepth_);
      g.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, E, E);
      g.GenFramebuffers(1, &r->envFbo_);
    }
    if (g.GetError() != GL_NO_ERROR) {
      *error = "gl: error while creating the reflection passes";
      ok = false;
    }
  }
  scene.restoreState(*saved);
  if (!ok) return nullptr;
  return r;
}

DynamicReflections::~DynamicReflections() {
  DynGl& g = scene_.gl();
  for (auto* meshes : {&planeMeshes_, &curvedMeshes_})
    for (Mesh& m : *meshes) {
      g.DeleteVertexArrays(1, &m.vao);
      g.DeleteBuffers(1, &m.vbo);
    }
  if (!envMaps_.empty()) g.DeleteTextures(GLsizei(envMaps_.size()), envMaps_.data());
  const GLuint ts[] = {baseTex_, baseKsTex_, reflTex_};
  g.DeleteTextures(3, ts);
  const GLuint rbs[] = {depthStencil_, envDepth_};
  g.DeleteRenderbuffers(2, rbs);
  const GLuint fbs[] = {baseFbo_, reflFbo_, envFbo_};
  g.DeleteFramebuffers(3, fbs);
  for (GLuint p : {baseProgram_, depthProgram_, compositeProgram_, curvedProgram_})
    if (p) g.DeleteProgram(p);
}

bool DynamicReflections::framebuffers(int w, int h, std::string* error) {
  if (w == fbW_ && h == fbH_) return true;
  DynGl& g = scene_.gl();
  if (baseFbo_) {
    const GLuint ts[] = {baseTex_, baseKsTex_, reflTex_};
    g.DeleteTextures(3, ts);
    g.DeleteRenderbuffers(1, &depthStencil_);
  } else {
    g.GenFramebuffers(1, &baseFbo_);
    g.GenFramebuffers(1, &reflFbo_);
  }
  baseTex_ = g.texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
  baseKsTex_ = g.texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
  reflTex_ = g.texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
  g.GenRenderbuffers(1, &depthStencil_);
  g.BindRenderbuffer(GL_RENDERBUFFER, depthStencil_);
  g.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
  // Two framebuffers sharing one depth/stencil: the mirror's diffuse part is read by the pass
  // that writes the reflection, never attached while it is sampled.
  for (auto [fbo, tex] : {std::pair{baseFbo_, baseTex_}, std::pair{reflFbo_, reflTex_}}) {
    g.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    g.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
    g.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                              depthStencil_);
    if (fbo == baseFbo_) {  // the mirror texel's Ks beside its diffuse part
      g.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, baseKsTex_, 0);
      const GLenum both[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
      g.DrawBuffers(2, both);
    }
    if (g.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      *error = "gl: reflection framebuffer incomplete";
      return false;
    }
  }
  fbW_ = w, fbH_ = h;
  return true;
}

bool DynamicReflections::draw(const DynamicView& view, std::string* error) {
  bool any = false;
  for (const auto& o : scene_.gpuObjects()) any = any || o.desc.reflected;
  if (!any || (planes_.empty() && curved_.empty())) return true;
  DynGl& g = scene_.gl();
  const auto s = scene_.saveState();
  Camera cam = view.camera;
  cam.width = s->viewport[2];
  cam.height = s->viewport[3];
  bool ok = cam.width > 0 && cam.height > 0;
  if (!ok) *error = "dynamic reflections: the viewport is empty";
  if (ok && !planes_.empty()) ok = framebuffers(cam.width, cam.height, error);
  callerFbo_ = s->drawFbo;
  callerScissor_ = s->scissor;
  g.Disable(GL_SCISSOR_TEST);
  g.Disable(GL_BLEND);
  g.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  for (size_t k = 0; ok && k < planes_.size(); ++k) ok = drawPlane(k, view, cam, s->viewport);
  for (size_t k = 0; ok && k < curved_.size(); ++k) ok = drawCurved(k, view, cam, s->viewport);
  if (ok && g.GetError() != GL_NO_ERROR) {
    *error = "gl: error while drawing the dynamic reflections";
    ok = false;
  }
  scene_.restoreState(*s);
  return ok;
}

bool DynamicReflections::drawPlane(size_t k, const DynamicView& view, const Camera& cam,
                                   const GLint* vp) {
  DynGl& g = scene_.gl();
  const MirrorPlane& m = planes_[k];
  const float side = glm::dot(m.normal, glm::vec3(cam.eye)) - m.offset;
  if (side == 0.0f) return true;  // the eye in the mirror's plane sees no reflection
  const float s = side > 0.0f ? 1.0f : -1.0f;
  // Keep what is in front of the mirror (the eye's side), a hair off the plane.
  const float eps = 1e-5f * scene_.data().scene.bounds.diagonal();
  const glm::vec4 clip(s * m.normal, -s * m.offset - eps), noClip(0, 0, 0, 1);
  const glm::mat4 vpm = cam.viewProjection(view.nearPlane, view.farPlane), identity(1.0f);
  const glm::mat4 R = m.reflection();
  auto common = [&](GLuint p, const glm::mat4& world, const glm::vec4& plane) {
    g.UseProgram(p);
    g.UniformMatrix4fv(g.GetUniformLocation(p, "viewProjection"), 1, GL_FALSE, glm::value_ptr(vpm));
    g.UniformMatrix4fv(g.GetUniformLocation(p, "worldTransform"), 1, GL_FALSE,
                       glm::value_ptr(world));
    g.Uniform4fv(g.GetUniformLocation(p, "clipPlane"), 1, glm::value_ptr(plane));
  };
  // (a) Offscreen: stencil 1 on the mirror's pixels, and its diffuse radiance there.
  g.BindFramebuffer(GL_FRAMEBUFFER, baseFbo_);
  g.Viewport(0, 0, cam.width, cam.height);
  const float zero[4] = {0, 0, 0, 0};
  g.ClearBufferfv(GL_COLOR, 0, zero);
  g.ClearBufferfv(GL_COLOR, 1, zero);
  g.DepthMask(GL_TRUE);
  g.StencilMask(0xFF);
  g.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
  g.Disable(GL_DEPTH_TEST);
  g.Disable(GL_CULL_FACE);
  g.Disable(GL_POLYGON_OFFSET_FILL);
  g.Disable(GL_CLIP_DISTANCE0);
  g.FrontFace(GL_CCW);
  g.Enable(GL_STENCIL_TEST);
  g.StencilFunc(GL_ALWAYS, 1, 0xFF);
  g.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  common(baseProgram_, identity, noClip);
  scene_.bindStatic(baseProgram_, 0);
  g.BindVertexArray(planeMeshes_[k].vao);
  g.DrawArrays(GL_TRIANGLES, 0, planeMeshes_[k].vertices);
  // (b) The reflected world, inside the stencil, clipped to the eye's side of the mirror, with
  // the winding flipped by the mirror matrix: the static scene into depth, then the objects.
  g.BindFramebuffer(GL_FRAMEBUFFER, reflFbo_);
  g.ClearBufferfv(GL_COLOR, 0, zero);
  g.StencilFunc(GL_EQUAL, 1, 0xFF);
  g.StencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  g.Enable(GL_CLIP_DISTANCE0);
  g.FrontFace(GL_CW);
  g.Enable(GL_DEPTH_TEST);
  g.DepthFunc(GL_LESS);
  g.DepthMask(GL_TRUE);
  g.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  common(depthProgram_, R, clip);
  g.BindVertexArray(scene_.staticVao());
  g.DrawArrays(GL_TRIANGLES, 0, GLsizei(3 * scene_.data().scene.triangles.size()));
  g.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  g.Enable(GL_CULL_FACE);
  g.CullFace(GL_BACK);
  const GLuint op = scene_.objectProgram();
  common(op, R, clip);
  g.Uniform1i(g.GetUniformLocation(op, "mode"), 3);
  g.bindTexture(op, "baseRadiance", 4, GL_TEXTURE_2D, baseTex_);
  g.bindTexture(op, "baseSpecular", 5, GL_TEXTURE_2D, baseKsTex_);
  for (const auto& o : scene_.gpuObjects())
    if (o.desc.reflected) scene_.drawObject(o, op);
  // (c) Into the caller's framebuffer, on the mirror's triangles where they are visible.
  g.BindFramebuffer(GL_FRAMEBUFFER, GLuint(callerFbo_));
  g.Viewport(vp[0], vp[1], vp[2], vp[3]);
  if (callerScissor_) g.Enable(GL_SCISSOR_TEST);
  g.Disable(GL_STENCIL_TEST);
  g.Disable(GL_CLIP_DISTANCE0);
  g.Disable(GL_CULL_FACE);
  g.FrontFace(GL_CCW);
  g.DepthFunc(GL_LEQUAL);
  g.DepthMask(GL_FALSE);
  g.Enable(GL_POLYGON_OFFSET_FILL);
  g.PolygonOffset(-1.0f, -8.0f);  // the caller's depth of the mirror itself passes
  const GLuint cp = compositeProgram_;
  common(cp, identity, noClip);
  scene_.bindStatic(cp, 0);
  g.bindTexture(cp, "reflection", 4, GL_TEXTURE_2D, reflTex_);
  g.Uniform1i(g.GetUniformLocation(cp, "srgbCoded"),
              view.encoding == FramebufferEncoding::Srgb ? 1 : 0);
  g.BindVertexArray(planeMeshes_[k].vao);
  g.DrawArrays(GL_TRIANGLES, 0, planeMeshes_[k].vertices);
  g.Disable(GL_POLYGON_OFFSET_FILL);
  g.Disable(GL_SCISSOR_TEST);
  return true;
}

bool DynamicReflections::drawCurved(size_t k, const DynamicView& view, const Camera& cam,
                                    const GLint* vp) {
  DynGl& g = scene_.gl();
  const CurvedMirror& c = curved_[k];
  // The cube map of the dynamic objects seen from the surface's centre (linear radiance, alpha
  // = coverage), faces in the GL cube-map orientation.
  const int E = options_.envMapSize;
  const float diag = std::max(1e-6f, scene_.data().scene.bounds.diagonal());
  const glm::mat4 proj = glm::perspective(glm::radians(90.0f), 1.0f, 1e-3f * diag, 4.0f * diag);
  const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  g.BindFramebuffer(GL_FRAMEBUFFER, envFbo_);
  g.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, envDepth_);
  g.Viewport(0, 0, E, E);
  g.Disable(GL_STENCIL_TEST);
  g.Disable(GL_CULL_FACE);  // the cube faces' images are mirrored: no winding to trust
  g.Disable(GL_CLIP_DISTANCE0);
  g.Disable(GL_POLYGON_OFFSET_FILL);
  g.Enable(GL_DEPTH_TEST);
  g.DepthFunc(GL_LESS);
  g.DepthMask(GL_TRUE);
  const GLuint op = scene_.objectProgram();
  g.UseProgram(op);
  const glm::mat4 identity(1.0f);
  const glm::vec4 noClip(0, 0, 0, 1);
  g.UniformMatrix4fv(g.GetUniformLocation(op, "worldTransform"), 1, GL_FALSE,
                     glm::value_ptr(identity));
  g.Uniform4fv(g.GetUniformLocation(op, "clipPlane"), 1, glm::value_ptr(noClip));
  g.Uniform1i(g.GetUniformLocation(op, "mode"), 1);
  // The faces' cameras go to lightClip (lightPass 1), not to viewProjection: a CAVE slave
  // replaces uploads of a camera-named uniform by its wall's camera.
  g.Uniform1i(g.GetUniformLocation(op, "lightPass"), 1);
  const float zero[4] = {0, 0, 0, 0};
  for (int f = 0; f < 6; ++f) {
    g.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                           GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), envMaps_[k], 0);
    if (g.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return false;
    g.ClearBufferfv(GL_COLOR, 0, zero);
    g.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
    const glm::mat4 vpm = proj * glm::lookAt(c.centre, c.centre + dirs[f], ups[f]);
    g.UniformMatrix4fv(g.GetUniformLocation(op, "lightClip"), 1, GL_FALSE, glm::value_ptr(vpm));
    for (const auto& o : scene_.gpuObjects())
      if (o.desc.reflected) scene_.drawObject(o, op);
  }
  g.Uniform1i(g.GetUniformLocation(op, "lightPass"), 0);
  // The surface in the caller's framebuffer, where its reflected view vector meets an object.
  g.BindFramebuffer(GL_FRAMEBUFFER, GLuint(callerFbo_));
  g.Viewport(vp[0], vp[1], vp[2], vp[3]);
  if (callerScissor_) g.Enable(GL_SCISSOR_TEST);
  g.FrontFace(GL_CCW);
  g.DepthFunc(GL_LEQUAL);
  g.DepthMask(GL_FALSE);
  g.Enable(GL_POLYGON_OFFSET_FILL);
  g.PolygonOffset(-1.0f, -8.0f);
  const GLuint p = curvedProgram_;
  g.UseProgram(p);
  const glm::mat4 vpm = cam.viewProjection(view.nearPlane, view.farPlane);
  g.UniformMatrix4fv(g.GetUniformLocation(p, "viewProjection"), 1, GL_FALSE, glm::value_ptr(vpm));
  g.Uniform1i(g.GetUniformLocation(p, "srgbCoded"),
              view.encoding == FramebufferEncoding::Srgb ? 1 : 0);
  scene_.bindStatic(p, 0);
  g.bindTexture(p, "environment", 4, GL_TEXTURE_CUBE_MAP, envMaps_[k]);
  g.BindVertexArray(curvedMeshes_[k].vao);
  g.DrawArrays(GL_TRIANGLES, 0, curvedMeshes_[k].vertices);
  g.Disable(GL_POLYGON_OFFSET_FILL);
  g.Disable(GL_SCISSOR_TEST);
  return true;
}

}  // namespace glcave::vlf
