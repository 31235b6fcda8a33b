#include "vlfplugin/irradiance_volume_gl.h"

#include <GL/glcorearb.h>

#include <vector>

namespace glcave::vlf {

const char* const kIrradianceVolumeGlsl = R"GLSL(
uniform sampler3D irrVolume0, irrVolume1, irrVolume2, irrVolume3, irrVolume4, irrVolume5,
                  irrVolume6;
uniform vec3 irrLo, irrHi, irrBand;
uniform bool irrClamp;
// E(p, n) of the SH irradiance volume (vlfplugin/irradiance_volume.h for the convention):
// hardware trilinear of the validity-premultiplied coefficients, divided by the filtered validity.
vec3 irradianceVolume(vec3 p, vec3 n) {
  vec3 uvw = (p - irrLo) / (irrHi - irrLo);
  vec4 t0 = texture(irrVolume0, uvw), t1 = texture(irrVolume1, uvw), t2 = texture(irrVolume2, uvw);
  vec4 t3 = texture(irrVolume3, uvw), t4 = texture(irrVolume4, uvw), t5 = texture(irrVolume5, uvw);
  vec4 t6 = texture(irrVolume6, uvw);
  float w = t6.w;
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
  X(PFNGLUNIFORM3FPROC, Uniform3f)

struct GlIrradianceVolume::Gl {
#define IRV_DECL(type, name) type name = nullptr;
  IRV_GL_FUNCS(IRV_DECL)
#undef IRV_DECL
};

GlIrradianceVolume::GlIrradianceVolume() : gl_(std::make_unique<Gl>()) {}

GlIrradianceVolume::~GlIrradianceVolume() {
  if (gl_->DeleteTextures && tex_[0]) gl_->DeleteTextures(7, tex_.data());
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
  if (v.data.size() != v.voxels() * IrradianceVolume::kFloatsPerVoxel || v.voxels() == 0) {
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
  g.GenTextures(7, r->tex_.data());
  std::vector<float> plane(v.voxels() * 4);
  for (int t = 0; t < 7; ++t) {
    for (size_t i = 0; i < v.voxels(); ++i)
      for (int c = 0; c < 4; ++c)
        plane[4 * i + c] = v.data[i * IrradianceVolume::kFloatsPerVoxel + 4 * t + c];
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
  r->bytes_ = uint64_t(v.voxels()) * 7 * 4 * sizeof(float);
  return r;
}

void GlIrradianceVolume::bind(unsigned program, int firstUnit, ShWindow window,
                              bool clampZero) const {
  const Gl& g = *gl_;
  for (int t = 0; t < 7; ++t) {
    g.ActiveTexture(GLenum(GL_TEXTURE0 + firstUnit + t));
    g.BindTexture(GL_TEXTURE_3D, tex_[t]);
    const std::string name = "irrVolume" + std::to_string(t);
    g.Uniform1i(g.GetUniformLocation(program, name.c_str()), firstUnit + t);
  }
  const auto w = shWindowFactors(window);
  g.Uniform3f(g.GetUniformLocation(program, "irrBand"), float(w[0]), float(w[1]), float(w[2]));
  g.Uniform1i(g.GetUniformLocation(program, "irrClamp"), clampZero ? 1 : 0);
  g.Uniform3f(g.GetUniformLocation(program, "irrLo"), float(lo_.x), float(lo_.y), float(lo_.z));
  g.Uniform3f(g.GetUniformLocation(program, "irrHi"), float(hi_.x), float(hi_.y), float(hi_.z));
}

}  // namespace glcave::vlf
