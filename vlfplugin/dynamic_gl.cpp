#include "vlfplugin/dynamic_gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cstddef>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace glcave::vlf {

constexpr int kInfoWidth = 2048;  // triInfo texels per row
constexpr int kDataWidth = 4096;  // irradiance / emitter factor texels per row

const char* const kDynStaticCommon = R"(
uniform usampler2D triInfo;      // per triangle: (first texel, T, material, surface)
uniform sampler2D materials;     // per material 3 texels: Kd, Ke, Ks
uniform sampler2D irradiance;    // RGB E per texel side, index 2 texel + side, 4096 per row
uniform sampler2D emitterFactor; // RG (front, back) per (group, texel), 4096 per row
// Per texel Kd (index 3 texel), front-side Le (3 texel + 1) and Ks (3 texel + 2), 4096 per row,
// when perTexelColour is 1 (the VLF has textured albedo, emitters or specular reflectance,
// VlfData::albedoOf / emissionOf / specularOf); else the material's Kd, Ke and Ks.
uniform sampler2D texelColour;
uniform int perTexelColour;
uniform uint texelCount;
uniform int srgbCoded;           // the caller's framebuffer holds sRGB-coded radiance
const float kPi = 3.14159265358979;
uvec4 triFetch(uint t) { return texelFetch(triInfo, ivec2(int(t % 2048u), int(t / 2048u)), 0); }
vec3 materialFetch(uint m, int k) { return texelFetch(materials, ivec2(3 * int(m) + k, 0), 0).rgb; }
// TexelLayout::texelOf and subTriangleIndex (texels.cpp), in uint arithmetic.
uint texelOf(uvec4 info, vec2 b) {
  uint T = info.y;
  float x = max(b.x, 0.0) * float(T), y = max(b.y, 0.0) * float(T);
  uint i = min(uint(x), T - 1u), j = min(uint(y), T - 1u);
  if (i + j > T - 1u) { if (i > j) i = T - 1u - j; else j = T - 1u - i; }
  bool upper = (i + j < T - 1u) && (x - float(i)) + (y - float(j)) > 1.0;
  uint local = upper ? (T * (T + 1u)) / 2u + j * (T - 1u) - (j * (j - 1u)) / 2u + i
                     : j * T - (j * (j - 1u)) / 2u + i;
  return info.x + local;
}
vec3 irradianceFetch(uint texel, uint side) {
  uint k = 2u * texel + side;
  return texelFetch(irradiance, ivec2(int(k % 4096u), int(k / 4096u)), 0).rgb;
}
float factorFetch(int group, uint texel, uint side) {
  uint k = uint(group) * texelCount + texel;
  vec2 f = texelFetch(emitterFactor, ivec2(int(k % 4096u), int(k / 4096u)), 0).rg;
  return side == 0u ? f.r : f.g;
}
vec3 texelColourFetch(uvec4 info, uint texel, int k) {
  if (perTexelColour == 0) return materialFetch(info.z, k);
  uint i = 3u * texel + uint(k);
  return texelFetch(texelColour, ivec2(int(i % 4096u), int(i / 4096u)), 0).rgb;
}
vec3 albedoFetch(uvec4 info, uint texel) { return texelColourFetch(info, texel, 0); }
// The texel's specular reflectance: a textured metal's own (VlfData::specular), not the
// material's mean Ks.
vec3 specularFetch(uvec4 info, uint texel) { return texelColourFetch(info, texel, 2); }
// The diffuse part of a texel side's radiance, Le (front only) + Kd E / pi, as the VLF atlas.
vec3 diffuseRadiance(uvec4 info, uint texel, uint side) {
  vec3 r = albedoFetch(info, texel) * irradianceFetch(texel, side) / kPi;
  return side == 0u ? r + texelColourFetch(info, texel, 1) : r;
}
float srgbEncode1(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}
float srgbDecode1(float c) {
  c = clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}
vec3 encodeRadiance(vec3 l) {
  return srgbCoded != 0 ? vec3(srgbEncode1(l.r), srgbEncode1(l.g), srgbEncode1(l.b)) : l;
}
vec3 decodeRadiance(vec3 c) {
  return srgbCoded != 0 ? vec3(srgbDecode1(c.r), srgbDecode1(c.g), srgbDecode1(c.b)) : c;
}
// The texel of a texture covering the viewport under the fragment whose clip position is c
// (kDynStaticVertex's vClip): exactly gl_FragCoord - the viewport's origin when the texture has
// the viewport's size, and the same place in it when it has not (a CAVE wall).
ivec2 viewportTexel(vec4 c, ivec2 size) {
  vec2 uv = (c.xy / c.w) * 0.5 + 0.5;
  return clamp(ivec2(floor(uv * vec2(size))), ivec2(0), size - 1);
}
)";

const char* const kDynStaticVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec2 bary;
layout(location = 2) in uint tri;
uniform mat4 viewProjection;
uniform mat4 worldTransform;  // identity, or the mirror matrix of a reflection pass
uniform vec4 clipPlane;       // gl_ClipDistance[0] = dot(clipPlane, (world position, 1))
out vec3 worldPos;
out vec2 vBary;
flat out uint vTri;
// The clip position again, for passes that read a screen-sized texture at this fragment: by
// where it is in the viewport (0..1), not by gl_FragCoord, so the pass also works on a CAVE
// wall, whose viewport is another size and origin (an eye's half) than the master's.
out vec4 vClip;
void main() {
  worldPos = position;
  vBary = bary;
  vTri = tri;
  gl_ClipDistance[0] = dot(clipPlane, vec4(position, 1.0));
  gl_Position = viewProjection * worldTransform * vec4(position, 1.0);
  vClip = gl_Position;
}
)";

namespace {

const char* kObjectVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 objectModel;     // world from object
uniform mat4 viewProjection;
uniform mat4 worldTransform;  // identity, or a mirror matrix
uniform vec4 clipPlane;
// The shadow-map pass (lightPass 1) puts the light's clip matrix in lightClip, not in
// viewProjection: a CAVE slave reprojects uploads of a uniform named like a camera
// (*viewproj*, docs/cave-config.md) to its wall, which would move the shadow maps too.
uniform mat4 lightClip;
uniform int lightPass;
out vec3 worldPos;
out vec3 worldNormal;  // before the mirror matrix: the lit shading's (rigid objectModel)
void main() {
  vec4 w = objectModel * vec4(position, 1.0);
  worldPos = w.xyz;
  worldNormal = mat3(objectModel) * normal;
  gl_ClipDistance[0] = dot(clipPlane, w);
  gl_Position = lightPass != 0 ? lightClip * w : viewProjection * worldTransform * w;
}
)";

// mode 0: the object's radiance, coded as the caller's framebuffer; 1: linear radiance, alpha 1
// (environment maps); 2: linear depth along the light's axis (shadow maps); 3: a planar
// mirror's pixel: its diffuse part (baseRadiance at this pixel) + Ks x the object's radiance, Ks
// the mirror texel's under this pixel (baseSpecular, written beside baseRadiance).
const char* kObjectFragment = R"(
in vec3 worldPos;
in vec3 worldNormal;
uniform vec3 radiance;
uniform int lit;      // 1: albedo x E(p, n) / pi from the irradiance volume (kIrradianceVolumeGlsl)
uniform vec3 albedo;
uniform int mode;
uniform int srgbCoded;
uniform mat4 lightView;
uniform sampler2D baseRadiance;
uniform sampler2D baseSpecular;
layout(location = 0) out vec4 color;
float enc(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}
vec3 objectRadiance() {
  if (lit == 0) return radiance;
  vec3 n = worldNormal;
  if (dot(n, n) < 1e-12) return vec3(0.0);
  return albedo * irradianceVolume(worldPos, normalize(n)) / 3.14159265;
}
void main() {
  if (mode == 2) { color = vec4(-(lightView * vec4(worldPos, 1.0)).z, 0.0, 0.0, 1.0); return; }
  vec3 rad = objectRadiance();
  if (mode == 1) { color = vec4(rad, 1.0); return; }
  if (mode == 3) {
    vec3 base = texelFetch(baseRadiance, ivec2(gl_FragCoord.xy), 0).rgb;
    vec3 ks = texelFetch(baseSpecular, ivec2(gl_FragCoord.xy), 0).rgb;
    color = vec4(base + ks * rad, 1.0);
    return;
  }
  color = srgbCoded != 0 ? vec4(enc(rad.r), enc(rad.g), enc(rad.b), 1.0)
                         : vec4(rad, 1.0);
}
)";

}  // namespace

bool DynGl::load(void* (*loader)(const char*), std::string* error) {
  if (!loader) {
    *error = "gl: no GL loader (no context)";
    return false;
  }
#define VLF_DYN_LOAD(type, name)                     \
  name = reinterpret_cast<type>(loader("gl" #name)); \
  if (!name) {                                       \
    *error = "gl: entry point gl" #name " missing";  \
    return false;                                    \
  }
  VLF_DYN_GL_FUNCS(VLF_DYN_LOAD)
#undef VLF_DYN_LOAD
  return true;
}

GLuint DynGl::program(const std::string& vs, const std::string& fs, std::string* error) {
  auto compile = [&](GLenum type, const std::string& src) -> GLuint {
    const std::string full = "#version 330 core\n" + src;
    GLuint s = CreateShader(type);
    const char* p = full.c_str();
    ShaderSource(s, 1, &p, nullptr);
    CompileShader(s);
    GLint ok = 0;
    GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      GetShaderInfoLog(s, sizeof log, nullptr, log);
      for (char* c = log; *c; ++c)
        if (*c == '\n') *c = ' ';
      *error = std::string("GLSL compile failed: ") + log;
      DeleteShader(s);
      return 0;
    }
    return s;
  };
  const GLuint v = compile(GL_VERTEX_SHADER, vs);
  if (!v) return 0;
  const GLuint f = compile(GL_FRAGMENT_SHADER, fs);
  if (!f) {
    DeleteShader(v);
    return 0;
  }
  GLuint p = CreateProgram();
  AttachShader(p, v);
  AttachShader(p, f);
  LinkProgram(p);
  DeleteShader(v);
  DeleteShader(f);
  GLint ok = 0;
  GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    GetProgramInfoLog(p, sizeof log, nullptr, log);
    for (char* c = log; *c; ++c)
      if (*c == '\n') *c = ' ';
    *error = std::string("GLSL link failed: ") + log;
    DeleteProgram(p);
    return 0;
  }
  return p;
}

GLuint DynGl::texture(GLint internal, int w, int h, GLenum format, GLenum type, const void* data) {
  GLuint t = 0;
  GenTextures(1, &t);
  BindTexture(GL_TEXTURE_2D, t);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  TexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, data);
  return t;
}

void DynGl::bindTexture(GLuint prog, const char* name, int unit, GLenum target, GLuint tex) {
  ActiveTexture(GLenum(GL_TEXTURE0 + unit));
  BindTexture(target, tex);
  Uniform1i(GetUniformLocation(prog, name), unit);
}

DynamicMesh makeBoxMesh(glm::vec3 lo, glm::vec3 hi) {
  DynamicMesh m;
  for (int k = 0; k < 8; ++k)
    m.positions.push_back({(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z});
  // Outward counter-clockwise quads: -z, +z, -y, +y, -x, +x.
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q)
    for (int k : {f[0], f[1], f[2], f[0], f[2], f[3]}) m.indices.push_back(uint32_t(k));
  return m;
}

DynamicMesh makeQuadMesh(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
  DynamicMesh m;
  m.positions = {a, b, c, d};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

DynamicMesh makeLitBoxMesh(glm::vec3 lo, glm::vec3 hi) {
  const DynamicMesh box = makeBoxMesh(lo, hi);
  DynamicMesh m;
  for (size_t f = 0; f < 6; ++f) {
    // box's face f: triangles (q0 q1 q2) (q0 q2 q3) at indices 6 f .. 6 f + 5
    const uint32_t* t = &box.indices[6 * f];
    const uint32_t q[4] = {t[0], t[1], t[2], t[5]};
    const glm::vec3 n = glm::normalize(glm::cross(box.positions[q[1]] - box.positions[q[0]],
                                                  box.positions[q[2]] - box.positions[q[0]]));
    const uint32_t base = uint32_t(m.positions.size());
    for (uint32_t k : q) m.positions.push_back(box.positions[k]), m.normals.push_back(n);
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// GL state.

std::unique_ptr<DynamicScene::SavedState> DynamicScene::saveState() {
  DynGl& g = gl_;
  auto h = std::make_unique<SavedState>();
  g.GetIntegerv(GL_CURRENT_PROGRAM, &h->program);
  g.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &h->vao);
  g.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &h->arrayBuffer);
  g.GetIntegerv(GL_ACTIVE_TEXTURE, &h->activeTexture);
  g.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &h->drawFbo);
  g.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &h->readFbo);
  g.GetIntegerv(GL_RENDERBUFFER_BINDING, &h->renderbuffer);
  g.GetIntegerv(GL_VIEWPORT, h->viewport);
  for (int u = 0; u < SavedState::kUnits; ++u) {
    g.ActiveTexture(GLenum(GL_TEXTURE0 + u));
    g.GetIntegerv(GL_TEXTURE_BINDING_2D, &h->tex2d[u]);
    g.GetIntegerv(GL_TEXTURE_BINDING_2D_ARRAY, &h->texArray[u]);
    g.GetIntegerv(GL_TEXTURE_BINDING_CUBE_MAP, &h->texCube[u]);
  }
  g.ActiveTexture(GLenum(h->activeTexture));
  h->depthTest = g.IsEnabled(GL_DEPTH_TEST);
  h->stencilTest = g.IsEnabled(GL_STENCIL_TEST);
  h->blend = g.IsEnabled(GL_BLEND);
  h->cull = g.IsEnabled(GL_CULL_FACE);
  h->scissor = g.IsEnabled(GL_SCISSOR_TEST);
  h->polygonOffset = g.IsEnabled(GL_POLYGON_OFFSET_FILL);
  h->clip0 = g.IsEnabled(GL_CLIP_DISTANCE0);
  g.GetBooleanv(GL_DEPTH_WRITEMASK, &h->depthMask);
  g.GetBooleanv(GL_COLOR_WRITEMASK, h->colorMask);
  g.GetIntegerv(GL_DEPTH_FUNC, &h->depthFunc);
  g.GetIntegerv(GL_STENCIL_FUNC, &h->stencilFunc);
  g.GetIntegerv(GL_STENCIL_REF, &h->stencilRef);
  g.GetIntegerv(GL_STENCIL_VALUE_MASK, &h->stencilValueMask);
  g.GetIntegerv(GL_STENCIL_WRITEMASK, &h->stencilWriteMask);
  g.GetIntegerv(GL_STENCIL_FAIL, &h->stencilFail);
  g.GetIntegerv(GL_STENCIL_PASS_DEPTH_FAIL, &h->stencilZFail);
  g.GetIntegerv(GL_STENCIL_PASS_DEPTH_PASS, &h->stencilZPass);
  g.GetIntegerv(GL_BLEND_SRC_RGB, &h->srcRgb);
  g.GetIntegerv(GL_BLEND_DST_RGB, &h->dstRgb);
  g.GetIntegerv(GL_BLEND_SRC_ALPHA, &h->srcAlpha);
  g.GetIntegerv(GL_BLEND_DST_ALPHA, &h->dstAlpha);
  g.GetIntegerv(GL_FRONT_FACE, &h->frontFace);
  g.GetIntegerv(GL_CULL_FACE_MODE, &h->cullMode);
  g.GetFloatv(GL_POLYGON_OFFSET_FACTOR, &h->offsetFactor);
  g.GetFloatv(GL_POLYGON_OFFSET_UNITS, &h->offsetUnits);
  return h;
}

void DynamicScene::restoreState(const SavedState& h) {
  DynGl& g = gl_;
  auto enable = [&](GLenum cap, GLboolean on) { on ? g.Enable(cap) : g.Disable(cap); };
  g.UseProgram(GLuint(h.program));
  g.BindVertexArray(GLuint(h.vao));
  g.BindBuffer(GL_ARRAY_BUFFER, GLuint(h.arrayBuffer));
  g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(h.drawFbo));
  g.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(h.readFbo));
  g.BindRenderbuffer(GL_RENDERBUFFER, GLuint(h.renderbuffer));
  g.Viewport(h.viewport[0], h.viewport[1], h.viewport[2], h.viewport[3]);
  for (int u = 0; u < SavedState::kUnits; ++u) {
    g.ActiveTexture(GLenum(GL_TEXTURE0 + u));
    g.BindTexture(GL_TEXTURE_2D, GLuint(h.tex2d[u]));
    g.BindTexture(GL_TEXTURE_2D_ARRAY, GLuint(h.texArray[u]));
    g.BindTexture(GL_TEXTURE_CUBE_MAP, GLuint(h.texCube[u]));
  }
  g.ActiveTexture(GLenum(h.activeTexture));
  enable(GL_DEPTH_TEST, h.depthTest);
  enable(GL_STENCIL_TEST, h.stencilTest);
  enable(GL_BLEND, h.blend);
  enable(GL_CULL_FACE, h.cull);
  enable(GL_SCISSOR_TEST, h.scissor);
  enable(GL_POLYGON_OFFSET_FILL, h.polygonOffset);
  enable(GL_CLIP_DISTANCE0, h.clip0);
  g.DepthMask(h.depthMask);
  g.ColorMask(h.colorMask[0], h.colorMask[1], h.colorMask[2], h.colorMask[3]);
  g.DepthFunc(GLenum(h.depthFunc));
  g.StencilFunc(GLenum(h.stencilFunc), h.stencilRef, GLuint(h.stencilValueMask));
  g.StencilMask(GLuint(h.stencilWriteMask));
  g.StencilOp(GLenum(h.stencilFail), GLenum(h.stencilZFail), GLenum(h.stencilZPass));
  g.BlendFuncSeparate(GLenum(h.srcRgb), GLenum(h.dstRgb), GLenum(h.srcAlpha), GLenum(h.dstAlpha));
  g.FrontFace(GLenum(h.frontFace));
  g.CullFace(GLenum(h.cullMode));
  g.PolygonOffset(h.offsetFactor, h.offsetUnits);
}

// ---------------------------------------------------------------------------------------------
// Upload.

std::unique_ptr<DynamicScene> DynamicScene::createInCurrentContext(const VlfData& data,
                                                                   void* (*loader)(const char*),
                                                                   std::string* error) {
  std::unique_ptr<DynamicScene> s(new DynamicScene());
  if (!s->gl_.load(loader, error)) return nullptr;
  s->data_ = data;
  const auto saved = s->saveState();
  const bool ok = s->upload(error);
  s->restoreState(*saved);
  if (!ok) return nullptr;
  return s;
}

bool DynamicScene::upload(std::string* error) {
  DynGl& g = gl_;
  const Scene& sc = data_.scene;
  const size_t nt = sc.triangles.size(), nm = sc.materials.size();
  GLint maxTex = 0;
  g.GetIntegerv(GL_MAX_TEXTURE_SIZE, &maxTex);
  if (3 * nm > size_t(maxTex)) {
    *error = "dynamic: " + std::to_string(nm) + " materials exceed one texture row";
    return false;
  }
  if (data_.irradiance.size() != size_t{6} * data_.layout.count) {
    *error = "dynamic: the VLF's irradiance does not match its texels";
    return false;
  }
  objectProgram_ =
      g.program(kObjectVertex, std::string(kIrradianceVolumeGlsl) + kObjectFragment, error);
  if (!objectProgram_) return false;
  {
    // The volume's sampler3Ds on their own units from the start: two samplers of different
    // types on one unit (all default to 0, baseRadiance too) fail every draw.
    GLint prog = 0;
    g.GetIntegerv(GL_CURRENT_PROGRAM, &prog);
    g.UseProgram(objectProgram_);
    for (int t = 0; t < 9; ++t) {
      const std::string name =
          t < 7 ? "irrVolume" + std::to_string(t) : "irrFree" + std::to_string(t - 7);
      g.Uniform1i(g.GetUniformLocation(objectProgram_, name.c_str()), kIrradianceUnit + t);
    }
    g.UseProgram(GLuint(prog));
  }

  std::vector<glm::uvec4> info(size_t(kInfoWidth) * ((nt + kInfoWidth - 1) / kInfoWidth + 1));
  for (size_t t = 0; t < nt; ++t)
    info[t] = {data_.layout.offset[t], data_.layout.res[t], sc.triangles[t].material,
               sc.triangles[t].surface};
  texTriInfo_ = g.texture(GL_RGBA32UI, kInfoWidth, int(info.size() / kInfoWidth), GL_RGBA_INTEGER,
                          GL_UNSIGNED_INT, info.data());
  std::vector<glm::vec3> mats(std::max<size_t>(1, 3 * nm));
  for (size_t m = 0; m < nm; ++m) {
    mats[3 * m] = sc.materials[m].kd;
    mats[3 * m + 1] = sc.materials[m].ke;
    mats[3 * m + 2] = sc.materials[m].ks;
  }
  texMaterials_ = g.texture(GL_RGB32F, int(mats.size()), 1, GL_RGB, GL_FLOAT, mats.data());
  auto rowsFor = [](size_t n) { return std::max<size_t>(1, (n + kDataWidth - 1) / kDataWidth); };
  const size_t irrTexels = size_t{2} * data_.layout.count;
  if (rowsFor(irrTexels) > size_t(maxTex)) {
    *error = "dynamic: the irradiance exceeds the largest texture";
    return false;
  }
  std::vector<float> irr(rowsFor(irrTexels) * kDataWidth * 3, 0.0f);
  std::copy(data_.irradiance.begin(), data_.irradiance.end(), irr.begin());
  texIrradiance_ =
      g.texture(GL_RGB32F, kDataWidth, int(rowsFor(irrTexels)), GL_RGB, GL_FLOAT, irr.data());
  const size_t factorTexels = data_.emitters.factor.size() / 2;
  if (rowsFor(factorTexels) > size_t(maxTex)) {
    *error = "dynamic: the emitter visibility exceeds the largest texture";
    return false;
  }
  std::vector<float> fac(rowsFor(factorTexels) * kDataWidth * 2, 0.0f);
  std::copy(data_.emitters.factor.begin(), data_.emitters.factor.end(), fac.begin());
  texFactor_ =
      g.texture(GL_RG32F, kDataWidth, int(rowsFor(factorTexels)), GL_RG, GL_FLOAT, fac.data());
  // Per-texel Kd, Le and Ks where the VLF has any of them (1 x 1 unused otherwise: the sampler
  // must still have a texture of its own type on its unit).
  perTexelColour_ = !data_.albedo.empty() || !data_.emission.empty() || !data_.specular.empty();
  const size_t colTexels = size_t{3} * data_.layout.count;
  if (perTexelColour_) {
    if (rowsFor(colTexels) > size_t(maxTex)) {
      *error = "dynamic: the per-texel colours exceed the largest texture";
      return false;
    }
    std::vector<float> col(rowsFor(colTexels) * kDataWidth * 3, 0.0f);
    for (uint32_t t = 0; t < nt; ++t)
      for (uint32_t x = data_.layout.offset[t];
           x < data_.layout.offset[t] + data_.layout.res[t] * data_.layout.res[t]; ++x) {
        const Color3f kd = data_.albedoOf(t, x), le = data_.emissionOf(t, x),
                      ks = data_.specularOf(t, x);
        for (int c = 0; c < 3; ++c) {
          col[9 * size_t(x) + size_t(c)] = kd[c];
          col[9 * size_t(x) + 3 + size_t(c)] = le[c];
          col[9 * size_t(x) + 6 + size_t(c)] = ks[c];
        }
      }
    texTexelColour_ =
        g.texture(GL_RGB32F, kDataWidth, int(rowsFor(colTexels)), GL_RGB, GL_FLOAT, col.data());
  } else {
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    texTexelColour_ = g.texture(GL_RGB32F, 1, 1, GL_RGB, GL_FLOAT, zero);
  }

  struct Vertex {
    float p[3];
    float b[2];
    uint32_t tri;
  };
  std::vector<Vertex> verts;
  verts.reserve(3 * nt);
  const float bb[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  for (uint32_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const Point3f& p = sc.triangles[t].p[k];
      verts.push_back({{p.x, p.y, p.z}, {bb[k][0], bb[k][1]}, t});
    }
  g.GenVertexArrays(1, &staticVao_);
  g.BindVertexArray(staticVao_);
  g.GenBuffers(1, &staticVbo_);
  g.BindBuffer(GL_ARRAY_BUFFER, staticVbo_);
  g.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(Vertex)), verts.data(),
               GL_STATIC_DRAW);
  g.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
  g.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, b)));
  g.VertexAttribIPointer(2, 1, GL_UNSIGNED_INT, sizeof(Vertex),
                         reinterpret_cast<void*>(offsetof(Vertex, tri)));
  for (GLuint a = 0; a < 3; ++a) g.EnableVertexAttribArray(a);
  g.GenVertexArrays(1, &emptyVao_);
  if (g.GetError() != GL_NO_ERROR) {
    *error = "gl: error while uploading the dynamic passes' scene";
    return false;
  }
  return true;
}

DynamicScene::~DynamicScene() {
  if (!gl_.Finish) return;  // entry points never loaded: nothing was made
  DynGl& g = gl_;
  for (GpuObject& o : objects_) {
    g.DeleteVertexArrays(1, &o.vao);
    g.DeleteBuffers(1, &o.vbo);
    g.DeleteBuffers(1, &o.nbo);
    g.DeleteBuffers(1, &o.ibo);
  }
  g.DeleteVertexArrays(1, &staticVao_);
  g.DeleteVertexArrays(1, &emptyVao_);
  g.DeleteBuffers(1, &staticVbo_);
  const GLuint ts[] = {texTriInfo_, texMaterials_, texIrradiance_, texFactor_, texTexelColour_};
  g.DeleteTextures(5, ts);
  if (objectProgram_) g.DeleteProgram(objectProgram_);
}

void DynamicScene::bindStatic(GLuint program, int unit) {
  DynGl& g = gl_;
  g.bindTexture(program, "triInfo", unit, GL_TEXTURE_2D, texTriInfo_);
  g.bindTexture(program, "materials", unit + 1, GL_TEXTURE_2D, texMaterials_);
  g.bindTexture(program, "irradiance", unit + 2, GL_TEXTURE_2D, texIrradiance_);
  g.bindTexture(program, "emitterFactor", unit + 3, GL_TEXTURE_2D, texFactor_);
  // unit + 4, + 5: the passes' own textures.
  g.bindTexture(program, "texelColour", unit + 6, GL_TEXTURE_2D, texTexelColour_);
  g.Uniform1i(g.GetUniformLocation(program, "perTexelColour"), perTexelColour_ ? 1 : 0);
  g.Uniform1ui(g.GetUniformLocation(program, "texelCount"), data_.layout.count);
}

int DynamicScene::addObject(const DynamicObjectDesc& desc) {
  DynGl& g = gl_;
  GLint vao = 0, ab = 0;
  g.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
  g.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &ab);
  GpuObject o;
  o.desc = desc;
  g.GenVertexArrays(1, &o.vao);
  g.GenBuffers(1, &o.vbo);
  g.GenBuffers(1, &o.nbo);
  g.GenBuffers(1, &o.ibo);
  fillBuffers(&o);
  g.BindVertexArray(GLuint(vao));
  g.BindBuffer(GL_ARRAY_BUFFER, GLuint(ab));
  objects_.push_back(o);
  return int(objects_.size() - 1);
}

void DynamicScene::updateMesh(int id, DynamicMesh mesh) {
  DynGl& g = gl_;
  GLint vao = 0, ab = 0;
  g.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
  g.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &ab);
  GpuObject& o = objects_[size_t(id)];
  o.desc.mesh = std::move(mesh);
  fillBuffers(&o);
  g.BindVertexArray(GLuint(vao));
  g.BindBuffer(GL_ARRAY_BUFFER, GLuint(ab));
}

// Positions (location 0), normals (location 1; the face normals around each vertex where the
// mesh has none) and indices into o's buffers; leaves o's VAO bound.
void DynamicScene::fillBuffers(GpuObject* o) {
  DynGl& g = gl_;
  const DynamicMesh& m = o->desc.mesh;
  std::vector<uint32_t> idx;
  for (uint32_t i : m.indices)
    if (i < m.positions.size()) idx.push_back(i);  // an index past the mesh is dropped
  idx.resize(idx.size() / 3 * 3);
  std::vector<glm::vec3> normals = m.normals;
  if (normals.size() != m.positions.size()) {
    normals.assign(m.positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      const glm::vec3 a = m.positions[idx[t]], b = m.positions[idx[t + 1]],
                      c = m.positions[idx[t + 2]];
      const glm::vec3 n = glm::cross(b - a, c - a);  // length = twice the area
      for (int k = 0; k < 3; ++k) normals[idx[t + size_t(k)]] += n;
    }
  }
  o->indexCount = GLsizei(idx.size());
  g.BindVertexArray(o->vao);
  g.BindBuffer(GL_ARRAY_BUFFER, o->vbo);
  g.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(m.positions.size() * sizeof(glm::vec3)),
               m.positions.data(), GL_DYNAMIC_DRAW);
  g.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
  g.EnableVertexAttribArray(0);
  g.BindBuffer(GL_ARRAY_BUFFER, o->nbo);
  g.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(normals.size() * sizeof(glm::vec3)), normals.data(),
               GL_DYNAMIC_DRAW);
  g.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
  g.EnableVertexAttribArray(1);
  g.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, o->ibo);
  g.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * 4), idx.data(), GL_DYNAMIC_DRAW);
}

std::vector<glm::vec3> DynamicScene::worldCorners(bool (*filter)(const DynamicObjectDesc&)) const {
  std::vector<glm::vec3> out;
  for (const GpuObject& o : objects_) {
    if (!filter(o.desc) || o.desc.mesh.positions.empty()) continue;
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : o.desc.mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 c((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
      out.push_back(glm::vec3(o.desc.worldFromObject * glm::vec4(c, 1.0f)));
    }
  }
  return out;
}

void DynamicScene::drawObject(const GpuObject& o, GLuint program) const {
  const DynGl& g = gl_;
  g.UniformMatrix4fv(g.GetUniformLocation(program, "objectModel"), 1, GL_FALSE,
                     glm::value_ptr(o.desc.worldFromObject));
  g.Uniform3fv(g.GetUniformLocation(program, "radiance"), 1, glm::value_ptr(o.desc.radiance));
  const bool lit = o.desc.irradianceLit && volume_;
  g.Uniform1i(g.GetUniformLocation(program, "lit"), lit ? 1 : 0);
  if (lit) {
    GLint active = 0;
    g.GetIntegerv(GL_ACTIVE_TEXTURE, &active);
    volume_->bind(program, kIrradianceUnit, window_, clampZero_);
    g.Uniform3fv(g.GetUniformLocation(program, "albedo"), 1, glm::value_ptr(o.desc.albedo));
    g.ActiveTexture(GLenum(active));
  }
  g.BindVertexArray(o.vao);
  g.DrawElements(GL_TRIANGLES, o.indexCount, GL_UNSIGNED_INT, nullptr);
}

bool DynamicScene::drawDirect(const DynamicView& view, std::string* error) {
  DynGl& g = gl_;
  const auto s = saveState();
  Camera cam = view.camera;
  cam.width = s->viewport[2];
  cam.height = s->viewport[3];
  if (cam.width < 1 || cam.height < 1) {
    *error = "dynamic: the viewport is empty";
    return false;
  }
  const glm::mat4 vp = cam.viewProjection(view.nearPlane, view.farPlane);
  const glm::mat4 identity(1.0f);
  g.Enable(GL_DEPTH_TEST);
  g.DepthFunc(GL_LESS);
  g.DepthMask(GL_TRUE);
  g.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  g.Disable(GL_STENCIL_TEST);
  g.Disable(GL_BLEND);
  g.Disable(GL_POLYGON_OFFSET_FILL);
  g.Disable(GL_CLIP_DISTANCE0);
  g.Enable(GL_CULL_FACE);
  g.CullFace(GL_BACK);
  g.FrontFace(GL_CCW);
  const GLuint p = objectProgram_;
  g.UseProgram(p);
  g.UniformMatrix4fv(g.GetUniformLocation(p, "viewProjection"), 1, GL_FALSE, glm::value_ptr(vp));
  g.UniformMatrix4fv(g.GetUniformLocation(p, "worldTransform"), 1, GL_FALSE,
                     glm::value_ptr(identity));
  g.Uniform1i(g.GetUniformLocation(p, "mode"), 0);
  // Never clipped (written clip distances clip on llvmpipe even with GL_CLIP_DISTANCE0 off).
  g.Uniform4f(g.GetUniformLocation(p, "clipPlane"), 0.0f, 0.0f, 0.0f, 1.0f);
  g.Uniform1i(g.GetUniformLocation(p, "srgbCoded"),
              view.encoding == FramebufferEncoding::Srgb ? 1 : 0);
  for (const GpuObject& o : objects_)
    if (o.desc.visibility == DynamicVisibility::Direct) drawObject(o, p);
  const bool ok = g.GetError() == GL_NO_ERROR;
  if (!ok) *error = "gl: error while drawing the dynamic objects";
  restoreState(*s);
  return ok;
}

// ---------------------------------------------------------------------------------------------
// Headless context and float target.

std::unique_ptr<HeadlessGl> HeadlessGl::create(std::string* error) {
  std::unique_ptr<HeadlessGl> h(new HeadlessGl());
  auto fail = [&](const std::string& why) -> std::unique_ptr<HeadlessGl> {
    *error = why;
    return nullptr;
  };
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) return fail("egl: eglGetPlatformDisplayEXT missing");
  EGLDisplay dpy = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor))
    return fail("egl: the surfaceless platform does not initialise (Mesa EGL needed)");
  h->dpy_ = dpy;
  if (!eglBindAPI(EGL_OPENGL_API)) return fail("egl: eglBindAPI(EGL_OPENGL_API) failed");
  const EGLint cfgAttribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, cfgAttribs, &cfg, 1, &n) || n < 1)
    return fail("egl: no desktop-GL config");
  const EGLint ctxAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                               3,
                               EGL_CONTEXT_MINOR_VERSION,
                               3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctxAttribs);
  if (ctx == EGL_NO_CONTEXT) return fail("egl: no OpenGL 3.3 core context");
  h->ctx_ = ctx;
  if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
    return fail("egl: eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context)");
  return h;
}

HeadlessGl::~HeadlessGl() {
  if (ctx_) {
    if (eglGetCurrentContext() == ctx_)
      eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy_, ctx_);
  }
  // The display is left initialised: GlVlfRenderer instances in the same process share it.
}

void* HeadlessGl::loader(const char* name) {
  return reinterpret_cast<void*>(eglGetProcAddress(name));
}

bool FloatTarget::create(DynGl& g, int w, int h, std::string* error) {
  width = w;
  height = h;
  color = g.texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, nullptr);
  g.GenRenderbuffers(1, &depthStencil);
  g.BindRenderbuffer(GL_RENDERBUFFER, depthStencil);
  g.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
  g.GenFramebuffers(1, &fbo);
  g.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  g.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
  g.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            depthStencil);
  if (g.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    *error = "gl: float target incomplete";
    return false;
  }
  g.Viewport(0, 0, w, h);
  return true;
}

void FloatTarget::destroy(DynGl& g) {
  g.DeleteFramebuffers(1, &fbo);
  g.DeleteTextures(1, &color);
  g.DeleteRenderbuffers(1, &depthStencil);
  fbo = color = depthStencil = 0;
}

RgbImage FloatTarget::read(DynGl& g) const {
  std::vector<float> px(size_t(width) * size_t(height) * 4);
  g.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  g.ReadBuffer(GL_COLOR_ATTACHMENT0);
  g.PixelStorei(GL_PACK_ALIGNMENT, 1);
  g.ReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, px.data());
  RgbImage out(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c)
        out.at(x, height - 1 - y)[c] = px[(size_t(y) * size_t(width) + size_t(x)) * 4 + c];
  return out;
}

}  // namespace glcave::vlf
