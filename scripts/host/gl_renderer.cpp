#include "scripts/host/gl_renderer.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>

#include "scripts/host/wall_reference.h"

namespace glcave::host {

// The GL 3.3 entry points the renderer uses, resolved through the host's display.
struct GlRenderer::Gl {
#define GLCAVE_GL_FUNCS(X)                                                                    \
  X(unsigned, glCreateShader, (unsigned))                                                     \
  X(void, glShaderSource, (unsigned, int, const char* const*, const int*))                    \
  X(void, glCompileShader, (unsigned))                                                        \
  X(void, glGetShaderiv, (unsigned, unsigned, int*))                                          \
  X(void, glGetShaderInfoLog, (unsigned, int, int*, char*))                                   \
  X(unsigned, glCreateProgram, ())                                                            \
  X(void, glAttachShader, (unsigned, unsigned))                                               \
  X(void, glBindAttribLocation, (unsigned, unsigned, const char*))                            \
  X(void, glLinkProgram, (unsigned))                                                          \
  X(void, glGetProgramiv, (unsigned, unsigned, int*))                                         \
  X(void, glGetProgramInfoLog, (unsigned, int, int*, char*))                                  \
  X(void, glUseProgram, (unsigned))                                                           \
  X(int, glGetUniformLocation, (unsigned, const char*))                                       \
  X(void, glUniformMatrix4fv, (int, int, unsigned char, const float*))                        \
  X(void, glUniform3fv, (int, int, const float*))                                             \
  X(void, glUniform4fv, (int, int, const float*))                                             \
  X(void, glUniformMatrix3fv, (int, int, unsigned char, const float*))                        \
  X(void, glUniform1i, (int, int))                                                            \
  X(void, glUniform2f, (int, float, float))                                                   \
  X(void, glGenTextures, (int, unsigned*))                                                    \
  X(void, glBindTexture, (unsigned, unsigned))                                                \
  X(void, glActiveTexture, (unsigned))                                                        \
  X(void, glTexImage2D, (unsigned, int, int, int, int, int, unsigned, unsigned, const void*)) \
  X(void, glTexParameteri, (unsigned, unsigned, int))                                         \
  X(void, glGenerateMipmap, (unsigned))                                                       \
  X(void, glPixelStorei, (unsigned, int))                                                     \
  X(void, glDeleteTextures, (int, const unsigned*))                                           \
  X(void, glGenVertexArrays, (int, unsigned*))                                                \
  X(void, glBindVertexArray, (unsigned))                                                      \
  X(void, glGenBuffers, (int, unsigned*))                                                     \
  X(void, glBindBuffer, (unsigned, unsigned))                                                 \
  X(void, glBufferData, (unsigned, long, const void*, unsigned))                              \
  X(void, glVertexAttribPointer, (unsigned, int, unsigned, unsigned char, int, const void*))  \
  X(void, glEnableVertexAttribArray, (unsigned))                                              \
  X(void, glDrawElements, (unsigned, int, unsigned, const void*))                             \
  X(void, glEnable, (unsigned))                                                               \
  X(void, glViewport, (int, int, int, int))                                                   \
  X(void, glClearColor, (float, float, float, float))                                         \
  X(void, glClear, (unsigned))                                                                \
  X(void, glDeleteBuffers, (int, const unsigned*))                                            \
  X(void, glDeleteVertexArrays, (int, const unsigned*))                                       \
  X(void, glDeleteProgram, (unsigned))
#define GLCAVE_DECLARE(ret, name, args) ret(*name) args = nullptr;
  GLCAVE_GL_FUNCS(GLCAVE_DECLARE)
#undef GLCAVE_DECLARE
};

namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 texcoord0;
layout(location = 3) in vec2 texcoord1;
layout(location = 4) in vec4 tangent;  // xyz: +u; w: handedness
uniform mat4 viewProjection;  // a name CAVE walls take for a combined matrix
uniform mat4 model;           // the node's world matrix
uniform mat3 normalMatrix;
out vec3 worldPos;
out vec3 worldNormal;
out vec4 worldTangent;
out vec2 uv0;
out vec2 uv1;
void main() {
  vec4 w = model * vec4(position, 1.0);
  worldPos = w.xyz;
  worldNormal = normalMatrix * normal;
  // A tangent is a direction in the surface: it follows the model matrix; a mirroring matrix
  // turns the bitangent cross(n, t) around, so the handedness turns with it.
  mat3 m = mat3(model);
  worldTangent = vec4(m * tangent.xyz, determinant(m) < 0.0 ? -tangent.w : tangent.w);
  uv0 = texcoord0;
  uv1 = texcoord1;
  gl_Position = viewProjection * w;
}
)";

// Lights: pos.w is the type (0 directional, 1 point, 2 spot); dir is where the light points;
// color is colour * intensity; param is (range, cos outer cone, cos inner cone).
// Textures (bit k of `maps`, unit k; bit k of `uvSets`: read with uv1): 0 base colour (sRGB),
// 1 metallic-roughness (B metal, G roughness), 2 normal (tangent space), 3 occlusion (R),
// 4 emissive (sRGB). glTF 2.0 3.9.
const char* kFragment = R"(#version 330 core
in vec3 worldPos;
in vec3 worldNormal;
in vec4 worldTangent;
in vec2 uv0;
in vec2 uv1;
uniform vec3 eye;
uniform vec4 viewDir;     // w = 1: orthographic, every view ray along xyz
uniform vec4 baseColor;
uniform vec3 emissive;
uniform vec3 ambient;
uniform int srgbOutput;
uniform int pbr;          // 1: glTF metallic-roughness, 0: Lambert
uniform vec2 metalRough;  // metallicFactor, roughnessFactor
uniform int maps;
uniform int uvSets;
uniform vec2 mapParams;   // normalTexture.scale, occlusionTexture.strength
uniform sampler2D baseTexture;      // GL_SRGB8_ALPHA8: sampled as linear
uniform sampler2D metalRoughTexture;
uniform sampler2D normalTexture;
uniform sampler2D occlusionTexture;
uniform sampler2D emissiveTexture;  // GL_SRGB8_ALPHA8
uniform int lightCount;         // -1: the head light
uniform vec4 lightPos[8];
uniform vec3 lightDir[8];
uniform vec3 lightColor[8];
uniform vec3 lightParam[8];
out vec4 color;
const float PI = 3.14159265;
bool has(int k) { return ((maps >> k) & 1) != 0; }
vec2 uvOf(int k) { return ((uvSets >> k) & 1) != 0 ? uv1 : uv0; }
// glTF 2.0 Appendix B: Schlick Fresnel, Trowbridge-Reitz (GGX) distribution, height-
// correlated Smith visibility. Scaled by pi so that, as in the Lambert model, a white rough
// dielectric lit head-on by E = 1 is about its base colour.
vec3 brdf(vec3 base, float metallic, float roughness, vec3 n, vec3 v, vec3 l) {
  vec3 h = normalize(l + v);
  float nl = max(dot(n, l), 0.0), nv = max(dot(n, v), 1e-4), nh = max(dot(n, h), 0.0);
  float vh = max(dot(v, h), 0.0);
  float a = roughness * roughness, a2 = max(a * a, 1e-6);
  vec3 f0 = mix(vec3(0.04), base, metallic);
  vec3 f = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
  float d = a2 / (PI * pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
  float vis = 0.5 / max(nl * sqrt(nv * nv * (1.0 - a2) + a2) + nv * sqrt(nl * nl * (1.0 - a2) + a2), 1e-6);
  vec3 diffuse = (1.0 - f) * mix(base, vec3(0.0), metallic) / PI;
  return PI * (diffuse + f * d * vis) * nl;
}
vec3 encode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
void main() {
  vec4 base = baseColor;
  if (has(0)) base *= texture(baseTexture, uvOf(0));
  vec3 n = normalize(worldNormal);
  vec3 v = viewDir.w > 0.5 ? -viewDir.xyz : normalize(eye - worldPos);
  float side = dot(n, v) < 0.0 ? -1.0 : 1.0;  // two-sided: the back face's normals reversed
  if (has(2)) {
    vec3 t = worldTangent.xyz - n * dot(n, worldTangent.xyz);
    t = dot(t, t) > 1e-12 ? normalize(t) : vec3(0.0);
    vec3 b = cross(n, t) * (worldTangent.w < 0.0 ? -1.0 : 1.0);
    vec3 tn = texture(normalTexture, uvOf(2)).xyz * 2.0 - 1.0;
    tn.xy *= mapParams.x;
    n = normalize(t * tn.x + b * tn.y + n * tn.z);
  }
  n *= side;
  vec3 light = ambient;
  vec3 lit = vec3(0.0);  // pbr: the lights' reflected radiance
  float metallic = clamp(metalRough.x, 0.0, 1.0), roughness = clamp(metalRough.y, 0.0, 1.0);
  if (has(1)) {
    vec4 mr = texture(metalRoughTexture, uvOf(1));
    metallic *= mr.b;
    roughness *= mr.g;
  }
  float ao = has(3) ? 1.0 + mapParams.y * (texture(occlusionTexture, uvOf(3)).r - 1.0) : 1.0;
  light *= ao;
  vec3 glow = emissive;
  if (has(4)) glow *= texture(emissiveTexture, uvOf(4)).rgb;
  if (lightCount < 0) {
    if (pbr != 0) lit += 0.8 * brdf(base.rgb, metallic, roughness, n, v, v);
    else light += vec3(0.8 * max(dot(n, v), 0.0));
  } else {
    for (int i = 0; i < lightCount; ++i) {
      vec3 l;
      float k = 1.0;
      if (lightPos[i].w < 0.5) {
        l = -lightDir[i];
      } else {
        vec3 d = lightPos[i].xyz - worldPos;
        float dist2 = max(dot(d, d), 1e-8);
        l = d * inversesqrt(dist2);
        k = 1.0 / dist2;
        float range = lightParam[i].x;
        if (range > 0.0) {
          float r = dist2 / (range * range);
          k *= clamp(1.0 - r * r, 0.0, 1.0);
        }
        if (lightPos[i].w > 1.5) {
          float cd = dot(-l, lightDir[i]);
          float t = clamp((cd - lightParam[i].y) / max(lightParam[i].z - lightParam[i].y, 1e-4), 0.0, 1.0);
          k *= t * t;
        }
      }
      if (pbr != 0) lit += lightColor[i] * k * brdf(base.rgb, metallic, roughness, n, v, l);
      else light += lightColor[i] * k * max(dot(n, l), 0.0);
    }
  }
  // pbr: the (occluded) ambient on the diffuse colour plus the specular at normal incidence.
  vec3 c = pbr != 0 ? glow + ambient * ao * (mix(base.rgb, vec3(0.0), metallic) +
                                             mix(vec3(0.04), base.rgb, metallic)) + lit
                    : glow + base.rgb * light;
  color = vec4(srgbOutput != 0 ? encode(c) : c, base.a);
}
)";

constexpr unsigned kVertexShader = 0x8B31, kFragmentShader = 0x8B30, kCompileStatus = 0x8B81,
                   kLinkStatus = 0x8B82, kArrayBuffer = 0x8892, kElementBuffer = 0x8893,
                   kStaticDraw = 0x88E4, kFloat = 0x1406, kUnsignedInt = 0x1405,
                   kTriangles = 0x0004, kDepthTest = 0x0B71, kTexture2d = 0x0DE1,
                   kTexture0 = 0x84C0, kSrgb8Alpha8 = 0x8C43, kRgba = 0x1908,
                   kUnsignedByte = 0x1401, kMinFilter = 0x2801, kMagFilter = 0x2800,
                   kWrapS = 0x2802, kWrapT = 0x2803, kUnpackAlignment = 0x0CF5;

}  // namespace

std::unique_ptr<GlRenderer> GlRenderer::create(const std::function<void*(const char*)>& load,
                                               std::string* error) {
  std::unique_ptr<GlRenderer> r(new GlRenderer());
  r->gl_ = std::make_unique<Gl>();
  Gl& g = *r->gl_;
#define GLCAVE_LOAD(ret, name, args)                                         \
  g.name = reinterpret_cast<ret(*) args>(load(#name));                       \
  if (!g.name) {                                                             \
    if (error) *error = "renderer: the GL has no " #name " (GL 3.3 needed)"; \
    return nullptr;                                                          \
  }
  GLCAVE_GL_FUNCS(GLCAVE_LOAD)
#undef GLCAVE_LOAD
  auto compile = [&](unsigned kind, const char* src) -> unsigned {
    unsigned s = g.glCreateShader(kind);
    g.glShaderSource(s, 1, &src, nullptr);
    g.glCompileShader(s);
    int ok = 0;
    g.glGetShaderiv(s, kCompileStatus, &ok);
    if (!ok) {
      char log[1024] = "";
      g.glGetShaderInfoLog(s, sizeof log, nullptr, log);
      if (error) *error = std::string("renderer: shader does not compile: ") + log;
      return 0;
    }
    return s;
  };
  unsigned vs = compile(kVertexShader, kVertex), fs = compile(kFragmentShader, kFragment);
  if (!vs || !fs) return nullptr;
  r->program_ = g.glCreateProgram();
  g.glAttachShader(r->program_, vs);
  g.glAttachShader(r->program_, fs);
  g.glLinkProgram(r->program_);
  int ok = 0;
  g.glGetProgramiv(r->program_, kLinkStatus, &ok);
  if (!ok) {
    char log[1024] = "";
    g.glGetProgramInfoLog(r->program_, sizeof log, nullptr, log);
    if (error) *error = std::string("renderer: program does not link: ") + log;
    return nullptr;
  }
  r->u_clip_ = g.glGetUniformLocation(r->program_, "viewProjection");
  // The CAVE camera call (docs/gl-stream.md): under the shim the walls then know the camera
  // exactly. EGL answers null without the shim; GLX gives a do-nothing stub.
  r->camera_ = reinterpret_cast<void (*)(const float*, const float*)>(load("glcaveCameraMatrices"));
  r->u_model_ = g.glGetUniformLocation(r->program_, "model");
  r->u_normal_ = g.glGetUniformLocation(r->program_, "normalMatrix");
  r->u_ambient_ = g.glGetUniformLocation(r->program_, "ambient");
  r->u_srgb_ = g.glGetUniformLocation(r->program_, "srgbOutput");
  r->u_pbr_ = g.glGetUniformLocation(r->program_, "pbr");
  r->u_metal_rough_ = g.glGetUniformLocation(r->program_, "metalRough");
  r->u_maps_ = g.glGetUniformLocation(r->program_, "maps");
  r->u_uv_sets_ = g.glGetUniformLocation(r->program_, "uvSets");
  r->u_map_params_ = g.glGetUniformLocation(r->program_, "mapParams");
  r->u_view_dir_ = g.glGetUniformLocation(r->program_, "viewDir");
  const char* samplers[kTexSlots] = {"baseTexture", "metalRoughTexture", "normalTexture",
                                     "occlusionTexture", "emissiveTexture"};
  for (int k = 0; k < kTexSlots; ++k)
    r->u_samplers_[k] = g.glGetUniformLocation(r->program_, samplers[k]);
  r->u_count_ = g.glGetUniformLocation(r->program_, "lightCount");
  r->u_lpos_ = g.glGetUniformLocation(r->program_, "lightPos");
  r->u_ldir_ = g.glGetUniformLocation(r->program_, "lightDir");
  r->u_lcolor_ = g.glGetUniformLocation(r->program_, "lightColor");
  r->u_lparam_ = g.glGetUniformLocation(r->program_, "lightParam");
  r->u_eye_ = g.glGetUniformLocation(r->program_, "eye");
  r->u_color_ = g.glGetUniformLocation(r->program_, "baseColor");
  r->u_emissive_ = g.glGetUniformLocation(r->program_, "emissive");
  return r;
}

GlRenderer::~GlRenderer() {
  if (!gl_) return;
  for (auto& m : meshes_) {
    gl_->glDeleteBuffers(kBuffers, m.vbo);
    gl_->glDeleteBuffers(1, &m.ibo);
    gl_->glDeleteVertexArrays(1, &m.vao);
  }
  if (!textures_.empty())
    gl_->glDeleteTextures(static_cast<int>(textures_.size()), textures_.data());
  if (program_) gl_->glDeleteProgram(program_);
}

int GlRenderer::addTexture(const TextureData& t) {
  Gl& g = *gl_;
  unsigned tex = 0;
  g.glGenTextures(1, &tex);
  g.glBindTexture(kTexture2d, tex);
  g.glPixelStorei(kUnpackAlignment, 1);
  // Rows in glTF order: the first row is v = 0, which GL's first row also is.
  g.glTexImage2D(kTexture2d, 0, static_cast<int>(t.srgb ? kSrgb8Alpha8 : kRgba), t.width, t.height,
                 0, kRgba, kUnsignedByte, t.rgba.data());
  g.glTexParameteri(kTexture2d, kWrapS, t.wrap_s);
  g.glTexParameteri(kTexture2d, kWrapT, t.wrap_t);
  g.glTexParameteri(kTexture2d, kMinFilter, t.min_filter);
  g.glTexParameteri(kTexture2d, kMagFilter, t.mag_filter);
  g.glGenerateMipmap(kTexture2d);
  g.glBindTexture(kTexture2d, 0);
  g.glPixelStorei(kUnpackAlignment, 4);
  textures_.push_back(tex);
  return static_cast<int>(textures_.size()) - 1;
}

int GlRenderer::add(const MeshData& data, const int* textures) {
  Gl& g = *gl_;
  Mesh m;
  m.count = static_cast<int>(data.indices.size());
  m.color = data.base_color;
  m.emissive = data.emissive;
  m.metallic = data.metallic;
  m.roughness = data.roughness;
  m.normal_scale = data.normal_scale;
  m.occlusion_strength = data.occlusion_strength;
  const size_t nv = data.positions.size();
  for (int k = 0; textures && k < kTexSlots; ++k) {
    const int uv = data.maps[k].uv;
    if (textures[k] < 0 || uv < 0 || uv > 1 || data.texcoords[uv].size() != nv) continue;
    if (k == kNormalTex && data.tangents.size() != nv) continue;
    m.textures[k] = textures[k];
    m.maps |= 1 << k;
    if (uv == 1) m.uv_sets |= 1 << k;
  }
  g.glGenVertexArrays(1, &m.vao);
  g.glBindVertexArray(m.vao);
  g.glGenBuffers(kBuffers, m.vbo);
  auto upload = [&](unsigned attr, int size, const void* bytes, size_t n) {
    g.glBindBuffer(kArrayBuffer, m.vbo[attr]);
    g.glBufferData(kArrayBuffer, static_cast<long>(n), bytes, kStaticDraw);
    g.glVertexAttribPointer(attr, size, kFloat, 0, 0, nullptr);
    g.glEnableVertexAttribArray(attr);
  };
  upload(0, 3, data.positions.data(), nv * sizeof(glm::vec3));
  upload(1, 3, data.normals.data(), data.normals.size() * sizeof(glm::vec3));
  for (unsigned k = 0; k < 2; ++k)
    if (data.texcoords[k].size() == nv)
      upload(2 + k, 2, data.texcoords[k].data(), nv * sizeof(glm::vec2));
  if (m.maps & (1 << kNormalTex)) upload(4, 4, data.tangents.data(), nv * sizeof(glm::vec4));
  g.glGenBuffers(1, &m.ibo);
  g.glBindBuffer(kElementBuffer, m.ibo);
  g.glBufferData(kElementBuffer, static_cast<long>(data.indices.size() * sizeof(uint32_t)),
                 data.indices.data(), kStaticDraw);
  g.glBindVertexArray(0);
  meshes_.push_back(m);
  return static_cast<int>(meshes_.size()) - 1;
}

glm::mat4 projectionOf(const Camera& cam, int width, int height) {
  if (cam.orthographic)  // glTF 2.0 3.10.3's matrix
    return glm::ortho(-cam.xmag, cam.xmag, -cam.ymag, cam.ymag, cam.znear, cam.zfar);
  float aspect = cam.aspect > 0 ? cam.aspect : float(width) / float(std::max(1, height));
  return cam.zfar > 0
             ? glm::perspective(glm::radians(cam.fovy_degrees), aspect, cam.znear, cam.zfar)
             : glm::infinitePerspective(glm::radians(cam.fovy_degrees), aspect, cam.znear);
}

void GlRenderer::render(const Camera& cam, int width, int height, const float clear[4],
                        const std::vector<SceneGraph::Draw>& draws,
                        const std::vector<SceneGraph::Lit>& lights, const Shading& shading) {
  Gl& g = *gl_;
  g.glViewport(0, 0, width, height);
  g.glClearColor(clear[0], clear[1], clear[2], clear[3]);
  g.glEnable(kDepthTest);
  g.glClear(0x00004000 | 0x00000100);
  glm::mat4 proj = projectionOf(cam, width, height);
  glm::mat4 view = glm::lookAt(cam.eye, cam.target, cam.up);
  glm::mat4 clip = proj * view;
  // --wall-view: one CAVE wall's eye instead of the camera's projection (wall_reference.h).
  if (float wall[16]; glcaveHostWallClip(wall)) clip = glm::make_mat4(wall) * view;
  if (camera_) camera_(glm::value_ptr(view), glm::value_ptr(proj));
  if (draws.empty()) return;
  g.glUseProgram(program_);
  g.glUniformMatrix4fv(u_clip_, 1, 0, glm::value_ptr(clip));
  g.glUniform3fv(u_eye_, 1, glm::value_ptr(cam.eye));
  g.glUniform3fv(u_ambient_, 1, glm::value_ptr(shading.ambient));
  g.glUniform1i(u_srgb_, shading.srgb_output ? 1 : 0);
  g.glUniform1i(u_pbr_, shading.pbr ? 1 : 0);
  for (int k = 0; k < kTexSlots; ++k) g.glUniform1i(u_samplers_[k], k);
  const glm::vec3 look = glm::normalize(cam.target - cam.eye);
  g.glUniform4fv(u_view_dir_, 1, glm::value_ptr(glm::vec4(look, cam.orthographic ? 1.0f : 0.0f)));
  int n = std::min(static_cast<int>(lights.size()), kMaxLights);
  glm::vec4 pos[kMaxLights];
  glm::vec3 dir[kMaxLights], col[kMaxLights], par[kMaxLights];
  for (int i = 0; i < n; ++i) {
    const auto& l = lights[static_cast<size_t>(i)];
    pos[i] = glm::vec4(l.position, static_cast<float>(l.light.type));
    dir[i] = l.direction;
    col[i] = l.light.color * l.light.intensity;
    par[i] = glm::vec3(l.light.range, std::cos(l.light.outer_cone), std::cos(l.light.inner_cone));
  }
  g.glUniform1i(u_count_, lights.empty() ? -1 : n);
  if (n > 0) {
    g.glUniform4fv(u_lpos_, n, glm::value_ptr(pos[0]));
    g.glUniform3fv(u_ldir_, n, glm::value_ptr(dir[0]));
    g.glUniform3fv(u_lcolor_, n, glm::value_ptr(col[0]));
    g.glUniform3fv(u_lparam_, n, glm::value_ptr(par[0]));
  }
  int bound[kTexSlots] = {-1, -1, -1, -1, -1};
  for (const auto& d : draws) {
    if (d.mesh < 0 || d.mesh >= static_cast<int>(meshes_.size())) continue;
    const Mesh& m = meshes_[static_cast<size_t>(d.mesh)];
    glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(d.world)));
    g.glUniformMatrix4fv(u_model_, 1, 0, glm::value_ptr(d.world));
    g.glUniformMatrix3fv(u_normal_, 1, 0, glm::value_ptr(nm));
    g.glUniform4fv(u_color_, 1, glm::value_ptr(m.color));
    g.glUniform3fv(u_emissive_, 1, glm::value_ptr(m.emissive));
    g.glUniform2f(u_metal_rough_, m.metallic, m.roughness);
    g.glUniform2f(u_map_params_, m.normal_scale, m.occlusion_strength);
    g.glUniform1i(u_maps_, m.maps);
    g.glUniform1i(u_uv_sets_, m.uv_sets);
    for (int k = 0; k < kTexSlots; ++k)
      if (m.textures[k] >= 0 && m.textures[k] != bound[k]) {
        g.glActiveTexture(kTexture0 + static_cast<unsigned>(k));
        g.glBindTexture(kTexture2d, textures_[static_cast<size_t>(m.textures[k])]);
        bound[k] = m.textures[k];
      }
    g.glBindVertexArray(m.vao);
    g.glDrawElements(kTriangles, m.count, kUnsignedInt, nullptr);
  }
  g.glBindVertexArray(0);
  for (int k = kTexSlots - 1; k >= 0; --k)
    if (bound[k] >= 0) {
      g.glActiveTexture(kTexture0 + static_cast<unsigned>(k));
      g.glBindTexture(kTexture2d, 0);
    }
  g.glActiveTexture(kTexture0);
  g.glUseProgram(0);
}

}  // namespace glcave::host
