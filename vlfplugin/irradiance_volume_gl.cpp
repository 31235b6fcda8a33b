#include "vlfplugin/irradiance_volume_gl.h"

#include <GL/glcorearb.h>

#include <vector>

namespace glcave::vlf {

const char* const kIrradianceVolumeGlsl = R"GLSL(
uniform sampler3D irrVolume0, irrVolume1, irrVolume2, irrVolume3, irrVolume4, irrVolume5,
                  irrVolume6, irrFree0, irrFree1;
uniform vec3 irrLo, irrHi, irrBand;
uniform ivec3 irrSize;
uniform bool irrClamp;
// The nine RGB coefficients packed in seven RGBA texels (validity-weighted sums), divided by the
// summed weight w, evaluated at n (vlfplugin/irradiance_volume.h for the convention).
vec3 irrEvaluate(vec4 t0, vec4 t1, vec4 t2, vec4 t3, vec4 t4, vec4 t5, vec4 t6, float w, vec3 n) {
  if (w <= 1e-6) return vec3(0.0);
  vec3 c0 = t0.xyz, c1 = vec3(t0.w, t1.xy), c2 = vec3(t1.zw, t2.x), c3 = t2.yzw;
  vec3 c4 = t3.xyz, c5 = vec3(t3.w, t4.xy), c6 = vec3(t4.zw, t5.x), c7 = t5.yzw, c8 = t6.xyz;
  n = normalize(n);
  vec3 e = irrBand.x * 0.2820948 * c0 +
           irrBand.y * 0.4886025 * (n.y * c1 + n.z * c2 + n.x * c3) +
           irrBand.z * (1.0925484 * (n.x * n.y * c4 + n.y * n.z * c5 + n.x * n.z * c7) +
                        0.3153916 * (3.0 * n.z * n.z - 1.0) * c6 +
                        0.5462742 * (n.x * n.x - n.y * n.y) * c8);
  e /= w;
  return irrClamp ? max(e, vec3(0.0)) : e;
}
// E(p, n): hardware trilinear of the validity-premultiplied coefficients, divided by the
// filtered validity (validity weights only).
vec3 irradianceVolume(vec3 p, vec3 n) {
  vec3 uvw = (p - irrLo) / (irrHi - irrLo);
  vec4 t6 = texture(irrVolume6, uvw);
  return irrEvaluate(texture(irrVolume0, uvw), texture(irrVolume1, uvw),
                     texture(irrVolume2, uvw), texture(irrVolume3, uvw),
                     texture(irrVolume4, uvw), texture(irrVolume5, uvw), t6, t6.w, n);
}
// The same with the axis wall test: the eight voxels fetched one by one, a voxel dropped when p
// lies beyond the free distance of its centre along an axis (a wall in between).
vec3 irradianceVolumeSealed(vec3 p, vec3 n) {
  vec3 spacing = (irrHi - irrLo) / vec3(irrSize);
  vec3 x = (p - irrLo) / spacing - 0.5;
  vec3 fl = floor(x);
  vec3 t = x - fl;
  ivec3 i0 = clamp(ivec3(fl), ivec3(0), irrSize - 1);
  ivec3 i1 = clamp(ivec3(fl) + 1, ivec3(0), irrSize - 1);
  vec4 a0 = vec4(0.0), a1 = vec4(0.0), a2 = vec4(0.0), a3 = vec4(0.0), a4 = vec4(0.0);
  vec4 a5 = vec4(0.0), a6 = vec4(0.0);
  float ws = 0.0;
  for (int k = 0; k < 8; ++k) {
    ivec3 b = ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    ivec3 idx = i0 + b * (i1 - i0);
    vec3 wv = mix(1.0 - t, t, vec3(b));
    float w = wv.x * wv.y * wv.z;
    if (w <= 0.0) continue;
    vec4 t6 = texelFetch(irrVolume6, idx, 0);
    if (t6.w <= 0.0) continue;
    vec3 o = clamp((p - (irrLo + (vec3(idx) + 0.5) * spacing)) / spacing, -1.0, 1.0);
    vec4 f0 = texelFetch(irrFree0, idx, 0);
    vec4 f1 = texelFetch(irrFree1, idx, 0);
    vec3 room = vec3(o.x >= 0.0 ? f0.x : f0.y, o.y >= 0.0 ? f0.z : f0.w, o.z >= 0.0 ? f1.x : f1.y);
    if (any(lessThan(room, abs(o)))) continue;
    a0 += w * texelFetch(irrVolume0, idx, 0);
    a1 += w * texelFetch(irrVolume1, idx, 0);
    a2 += w * texelFetch(irrVolume2, idx, 0);
    a3 += w * texelFetch(irrVolume3, idx, 0);
    a4 += w * texelFetch(irrVolume4, idx, 0);
    a5 += w * texelFetch(irrVolume5, idx, 0);
    a6 += w * t6;
    ws += w * t6.w;
  }
  return irrEvaluate(a0, a1, a2, a3, a4, a5, a6, ws, n);
}
)GLSL";

#define IRV_GL_FUNCS(X)                              \
  X(PFNGLGETERRORPROC, GetError)                     \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)               \
  X(PFNGLGENTEXTURESPROC, GenTextures)               \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)         \
  X(PFNGLBINDTEXTUREPROC, BindTexture)               \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)           \
  X(PFNGLTEXIMAGE3DPROC, TexImage3D)                 \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)           \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)               \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                   \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                   \
  X(PFNGLUNIFORM3IPROC, Uniform3i)

struct GlIrradianceVolume::Gl {
#define IRV_DECL(type, name) type name = nullptr;
  IRV_GL_FUNCS(IRV_DECL)
#undef IRV_DECL
};

GlIrradianceVolume::GlIrradianceVolume() : gl_(std::make_unique<Gl>()) {}

GlIrradianceVolume::~GlIrradianceVolume() {
  if (gl_->DeleteTextures && tex_[0]) gl_->DeleteTextures(GLsizei(tex_.size()), tex_.data());
}

std::unique_ptr<GlIrradianceVolume> GlIrradianceVolume::upload(const IrradianceVolume& v,
                                                               void* (*loader)(const char*),
                                                               std::string* error) {
  std::unique_ptr<GlIrradianceVolume> r(new GlIrradianceVolume());
  Gl& g = *r->gl_;
#define IRV_LOAD(type, name)                                          \
  g.name = reinterpret_cast<type>(loader("gl" #name));                \
  if (!g.name) {                                                      \
    *error = "irradiance volume: GL entry point gl" #name " missing"; \
    return nullptr;                                                   \
  }
  IRV_GL_FUNCS(IRV_LOAD)
#undef IRV_LOAD
  if (v.data.size() != v.voxels() * IrradianceVolume::kFloatsPerVoxel ||
      v.freeDistance.size() != v.voxels() * 6 || v.voxels() == 0) {
    *error = "irradiance volume: data does not match its sizes";
    return nullptr;
  }
  GLint maxSize = 0;
  g.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
  for (int a = 0; a < 3; ++a)
    if (v.n[a] > maxSize) {
      *error = "irradiance volume: " + std::to_string(v.n[a]) + " voxels on an axis, GL allows " +
               std::to_string(maxSize);
      return nullptr;
    }
  while (g.GetError() != GL_NO_ERROR) {
  }
  GLint prevTex = 0, prevUnpack = 0;
  g.GetIntegerv(GL_TEXTURE_BINDING_3D, &prevTex);
  g.GetIntegerv(GL_UNPACK_ALIGNMENT, &prevUnpack);
  g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
  g.GenTextures(GLsizei(r->tex_.size()), r->tex_.data());
  std::vector<float> plane(v.voxels() * 4);
  for (int t = 0; t < 9; ++t) {
    for (size_t i = 0; i < v.voxels(); ++i)
      for (int c = 0; c < 4; ++c) {
        const int f = 4 * (t - 7) + c;  // free distances: +x -x +y -y, then +z -z 0 0
        plane[4 * i + c] = t < 7 ? v.data[i * IrradianceVolume::kFloatsPerVoxel + 4 * t + c]
                                 : (f < 6 ? v.freeDistance[6 * i + size_t(f)] : 0.0f);
      }
    g.BindTexture(GL_TEXTURE_3D, r->tex_[t]);
    g.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    g.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    g.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    g.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    g.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    g.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
    g.TexImage3D(GL_TEXTURE_3D, 0, GL_RGBA32F, v.n[0], v.n[1], v.n[2], 0, GL_RGBA, GL_FLOAT,
                 plane.data());
  }
  g.BindTexture(GL_TEXTURE_3D, GLuint(prevTex));
  g.PixelStorei(GL_UNPACK_ALIGNMENT, prevUnpack);
  if (const GLenum e = g.GetError(); e != GL_NO_ERROR) {
    *error = "irradiance volume: GL error " + std::to_string(e) + " uploading the 3D textures";
    return nullptr;
  }
  r->lo_ = v.lo;
  r->hi_ = v.hi;
  r->n_ = v.n;
  r->bytes_ = uint64_t(v.voxels()) * 9 * 4 * sizeof(float);
  return r;
}

void GlIrradianceVolume::bind(unsigned program, int firstUnit, ShWindow window,
                              bool clampZero) const {
  const Gl& g = *gl_;
  for (int t = 0; t < 9; ++t) {
    g.ActiveTexture(GLenum(GL_TEXTURE0 + firstUnit + t));
    g.BindTexture(GL_TEXTURE_3D, tex_[t]);
    const std::string name =
        t < 7 ? "irrVolume" + std::to_string(t) : "irrFree" + std::to_string(t - 7);
    g.Uniform1i(g.GetUniformLocation(program, name.c_str()), firstUnit + t);
  }
  const auto w = shWindowFactors(window);
  g.Uniform3f(g.GetUniformLocation(program, "irrBand"), float(w[0]), float(w[1]), float(w[2]));
  g.Uniform1i(g.GetUniformLocation(program, "irrClamp"), clampZero ? 1 : 0);
  g.Uniform3f(g.GetUniformLocation(program, "irrLo"), float(lo_.x), float(lo_.y), float(lo_.z));
  g.Uniform3f(g.GetUniformLocation(program, "irrHi"), float(hi_.x), float(hi_.y), float(hi_.z));
  g.Uniform3i(g.GetUniformLocation(program, "irrSize"), n_[0], n_[1], n_[2]);
}

}  // namespace glcave::vlf
