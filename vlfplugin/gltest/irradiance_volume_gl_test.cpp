// The irradiance volume's GLSL snippet (hardware trilinear filtering of seven RGBA32F 3D
// textures) against the CPU evaluation, on a headless EGL context (llvmpipe): 4096 points and
// normals drawn into a float FBO, one pixel each.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "vlfplugin/bake.h"
#include "vlfplugin/irradiance_volume_gl.h"
#include "vlfplugin/test_scenes.h"

namespace glcave::vlf {
namespace {

#define T_GL_FUNCS(X)                                        \
  X(PFNGLGETERRORPROC, GetError)                             \
  X(PFNGLCREATESHADERPROC, CreateShader)                     \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                     \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                   \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                       \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)             \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                   \
  X(PFNGLATTACHSHADERPROC, AttachShader)                     \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                       \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                     \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)           \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                         \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)         \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                           \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)               \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)               \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)               \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)               \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)     \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus) \
  X(PFNGLGENTEXTURESPROC, GenTextures)                       \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                       \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                   \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                         \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                   \
  X(PFNGLVIEWPORTPROC, Viewport)                             \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                         \
  X(PFNGLREADPIXELSPROC, ReadPixels)                         \
  X(PFNGLGETSTRINGPROC, GetString)

struct Gl {
#define T_DECL(type, name) type name = nullptr;
  T_GL_FUNCS(T_DECL)
#undef T_DECL
};

void* eglLoader(const char* name) {
  return reinterpret_cast<void*>(eglGetProcAddress(name));
}

// A surfaceless EGL display and GL 3.3 core context, current on this thread.
struct Context {
  EGLDisplay dpy = EGL_NO_DISPLAY;
  EGLContext ctx = EGL_NO_CONTEXT;
  std::string error;
  Context() {
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay) {
      error = "eglGetPlatformDisplayEXT missing";
      return;
    }
    dpy = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, nullptr, nullptr) ||
        !eglBindAPI(EGL_OPENGL_API)) {
      error = "surfaceless EGL does not initialise";
      dpy = EGL_NO_DISPLAY;
      return;
    }
    const EGLint cfgAttribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                 EGL_NONE};
    EGLConfig cfg = nullptr;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, cfgAttribs, &cfg, 1, &n) || n < 1) {
      error = "no desktop-GL config";
      return;
    }
    const EGLint ctxAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                 3,
                                 EGL_CONTEXT_MINOR_VERSION,
                                 3,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_NONE};
    ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctxAttribs);
    if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
      error = "no current GL 3.3 core context";
  }
  ~Context() {
    if (dpy == EGL_NO_DISPLAY) return;
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (ctx != EGL_NO_CONTEXT) eglDestroyContext(dpy, ctx);
    eglTerminate(dpy);
  }
};

const char* kVertex = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID & 1) * 4 - 1, (gl_VertexID >> 1) * 4 - 1);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

const char* kFragmentHead = R"(#version 330 core
uniform sampler2D points, normals;
uniform bool sealed;
out vec4 colour;
)";
const char* kFragmentMain = R"(
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec3 p = texelFetch(points, px, 0).xyz;
  vec3 n = texelFetch(normals, px, 0).xyz;
  colour = vec4(sealed ? irradianceVolumeSealed(p, n) : irradianceVolume(p, n), 1.0);
}
)";

GLuint compile(const Gl& gl, GLenum type, const std::string& src, std::string* log) {
  const GLuint s = gl.CreateShader(type);
  const char* p = src.c_str();
  gl.ShaderSource(s, 1, &p, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[4096];
    gl.GetShaderInfoLog(s, sizeof buf, nullptr, buf);
    *log = buf;
    return 0;
  }
  return s;
}

GLuint floatTexture(const Gl& gl, int w, int h, const float* rgba) {
  GLuint t = 0;
  gl.GenTextures(1, &t);
  gl.BindTexture(GL_TEXTURE_2D, t);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, rgba);
  return t;
}

// Draws E(p, n) of the snippet for W x H points and normals (RGBA float each) into a float FBO.
class Harness {
 public:
  static constexpr int W = 64, H = 64;
  std::string error;
  explicit Harness() {
    if (!ctx_.error.empty()) {
      error = ctx_.error;
      return;
    }
#define T_LOAD(type, name)                                  \
  gl_.name = reinterpret_cast<type>(eglLoader("gl" #name)); \
  if (!gl_.name) {                                          \
    error = "gl" #name " missing";                          \
    return;                                                 \
  }
    T_GL_FUNCS(T_LOAD)
#undef T_LOAD
    std::string log;
    const GLuint vs = compile(gl_, GL_VERTEX_SHADER, kVertex, &log);
    const GLuint fs =
        compile(gl_, GL_FRAGMENT_SHADER,
                std::string(kFragmentHead) + kIrradianceVolumeGlsl + kFragmentMain, &log);
    if (!vs || !fs) {
      error = log;
      return;
    }
    prog_ = gl_.CreateProgram();
    gl_.AttachShader(prog_, vs);
    gl_.AttachShader(prog_, fs);
    gl_.LinkProgram(prog_);
    GLint linked = 0;
    gl_.GetProgramiv(prog_, GL_LINK_STATUS, &linked);
    if (!linked) {
      error = "link failed";
      return;
    }
    GLuint vao = 0, fbo = 0;
    gl_.GenVertexArrays(1, &vao);
    gl_.BindVertexArray(vao);
    gl_.ActiveTexture(GL_TEXTURE0);
    const GLuint target = floatTexture(gl_, W, H, nullptr);
    gl_.GenFramebuffers(1, &fbo);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target, 0);
    if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      error = "float FBO incomplete";
    gl_.UseProgram(prog_);
    gl_.Uniform1i(gl_.GetUniformLocation(prog_, "points"), 0);
    gl_.Uniform1i(gl_.GetUniformLocation(prog_, "normals"), 1);
    gl_.Viewport(0, 0, W, H);
  }
  std::string renderer() const {
    return reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
  }
  std::vector<float> draw(const GlIrradianceVolume& vol, const std::vector<float>& pts,
                          const std::vector<float>& nrm, ShWindow w, bool clamp, bool sealed) {
    gl_.ActiveTexture(GL_TEXTURE0);
    floatTexture(gl_, W, H, pts.data());
    gl_.ActiveTexture(GL_TEXTURE1);
    floatTexture(gl_, W, H, nrm.data());
    vol.bind(prog_, 2, w, clamp);
    gl_.Uniform1i(gl_.GetUniformLocation(prog_, "sealed"), sealed ? 1 : 0);
    gl_.DrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<float> out(W * H * 4);
    gl_.ReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, out.data());
    if (gl_.GetError() != GL_NO_ERROR) error = "GL error drawing";
    return out;
  }

 private:
  Context ctx_;
  Gl gl_;
  GLuint prog_ = 0;
};

// Worst relative difference GPU vs CPU (floor 1 % of the mean |E|), and the mean |E|.
std::pair<double, double> compare(const IrradianceVolume& vol, const std::vector<float>& pts,
                                  const std::vector<float>& nrm, const std::vector<float>& gpu,
                                  const IrradianceEval& how) {
  const int n = Harness::W * Harness::H;
  std::vector<glm::dvec3> cpu(n);
  double meanAbs = 0.0;
  for (int i = 0; i < n; ++i) {
    cpu[i] = evalIrradianceVolume(vol, glm::dvec3(pts[4 * i], pts[4 * i + 1], pts[4 * i + 2]),
                                  glm::dvec3(nrm[4 * i], nrm[4 * i + 1], nrm[4 * i + 2]), how);
    meanAbs += (std::abs(cpu[i].x) + std::abs(cpu[i].y) + std::abs(cpu[i].z)) / 3.0;
  }
  meanAbs /= n;
  double worst = 0.0;
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(double(gpu[4 * i + c]) - cpu[i][c]) /
                                  std::max(std::abs(cpu[i][c]), 0.01 * meanAbs));
  return {worst, meanAbs};
}

uint64_t lcg(uint64_t& s) {
  s = s * 6364136223846793005ull + 1442695040888963407ull;
  return s >> 11;
}
double uniform(uint64_t& s) {
  return double(lcg(s)) * (1.0 / 9007199254740992.0);
}
void randomNormal(uint64_t& s, float* out) {
  const double z = 2.0 * uniform(s) - 1.0, phi = 2.0 * std::numbers::pi * uniform(s);
  const double r = std::sqrt(1.0 - z * z);
  out[0] = float(r * std::cos(phi));
  out[1] = float(r * std::sin(phi));
  out[2] = float(z);
}

TEST(IrradianceVolumeGl, SnippetMatchesTheCpuEvaluation) {
  std::string error;
  auto scene = loadObj(GLCAVE_VLF_SCENES "/vlf_cornell_box.obj", &error);
  ASSERT_TRUE(scene) << error;
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 48;
  o.iterations = 6;
  o.threads = 2;
  const VlfData d = bakeScene(*scene, o, nullptr);
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  IrradianceVolumeOptions vo;
  vo.resolution = {7, 9, 8};  // not cubic, so an axis mix-up shows
  vo.gatherFrequency = 8;
  vo.threads = 2;
  const IrradianceVolume vol = buildIrradianceVolume(shading, rays, vo);
  ASSERT_GT(vol.validCount(), 0u);
  ASSERT_LT(vol.validCount(), vol.voxels());  // some inside the boxes: validity weights matter

  Harness h;
  ASSERT_TRUE(h.error.empty()) << h.error;
  auto gpuVol = GlIrradianceVolume::upload(vol, eglLoader, &error);
  ASSERT_TRUE(gpuVol) << error;
  EXPECT_EQ(gpuVol->gpuBytes(), uint64_t(vol.voxels()) * 36 * 4);

  // 64 x 64 points: uniform in the volume's box grown by a tenth (the clamped faces), normals
  // uniform on the sphere, plus the box's corners.
  const int n = Harness::W * Harness::H;
  std::vector<float> pts(n * 4, 1.0f), nrm(n * 4, 0.0f);
  uint64_t s = 99;
  const glm::dvec3 ext = vol.hi - vol.lo;
  for (int i = 0; i < n; ++i) {
    glm::dvec3 p = vol.lo - 0.1 * ext + glm::dvec3(uniform(s), uniform(s), uniform(s)) * 1.2 * ext;
    if (i < 8)
      p = glm::dvec3(i & 1 ? vol.hi.x : vol.lo.x, i & 2 ? vol.hi.y : vol.lo.y,
                     i & 4 ? vol.hi.z : vol.lo.z);
    for (int c = 0; c < 3; ++c) pts[4 * i + c] = float(p[c]);
    randomNormal(s, &nrm[4 * i]);
  }
  for (bool sealed : {false, true})
    for (ShWindow w : {ShWindow::kNone, ShWindow::kLanczos})
      for (bool clamp : {true, false}) {
        const auto out = h.draw(*gpuVol, pts, nrm, w, clamp, sealed);
        ASSERT_TRUE(h.error.empty()) << h.error;
        IrradianceEval how;
        how.window = w;
        how.clampZero = clamp;
        how.wallTest = sealed;
        const auto [worst, meanAbs] = compare(vol, pts, nrm, out, how);
        std::printf(
            "GL (%s) vs CPU, %s, window %s, clamp %d: worst relative difference %.3g "
            "over %d points (mean |E| %.3g)\n",
            h.renderer().c_str(), sealed ? "wall test" : "hardware trilinear", shWindowName(w),
            int(clamp), worst, n, meanAbs);
        EXPECT_GT(meanAbs, 0.01);
        EXPECT_LT(worst, 1e-3);
      }
  gpuVol.reset();
}

// Two closed rooms 0.1 m apart, only B lit (as the unit test): on the GPU the hardware-trilinear
// lookup leaks B's light into A beside the wall, the sealed one gives exactly 0 there.
TEST(IrradianceVolumeGl, SealedLookupKeepsLightOnItsSideOfTheWall) {
  Scene sc;
  const uint32_t wall = testing::addMaterial(sc, Color3f(0.6f));
  const uint32_t lamp = testing::addMaterial(sc, Color3f(0.0f), Color3f(20.0f));
  testing::addBox(sc, {0, 0, 0}, {1, 1, 1}, wall, true);
  testing::addBox(sc, {1.1f, 0, 0}, {2.1f, 1, 1}, wall, true);
  const uint32_t id = testing::addSurface(sc, lamp);
  testing::addQuad(sc, id, {1.4f, 0.98f, 0.3f}, {1.8f, 0.98f, 0.3f}, {1.8f, 0.98f, 0.7f},
                   {1.4f, 0.98f, 0.7f});
  sc.finalize();
  BakeOptions o;
  o.frequency = 4;
  o.resolution = 64;
  o.iterations = 6;
  o.threads = 2;
  const VlfData d = bakeScene(sc, o, nullptr);
  const VlfShading shading(d);
  const RayScene rays(d.scene);
  IrradianceVolumeOptions vo;
  vo.resolution = {6, 3, 3};
  vo.gatherFrequency = 8;
  vo.threads = 2;
  const IrradianceVolume vol = buildIrradianceVolume(shading, rays, vo);
  Harness h;
  ASSERT_TRUE(h.error.empty()) << h.error;
  std::string error;
  auto gpuVol = GlIrradianceVolume::upload(vol, eglLoader, &error);
  ASSERT_TRUE(gpuVol) << error;
  // Half the points in A within 10 cm of the wall, half in B within 10 cm of the lamp's floor
  // patch; random normals.
  const int n = Harness::W * Harness::H;
  std::vector<float> pts(n * 4, 1.0f), nrm(n * 4, 0.0f);
  uint64_t s = 7;
  for (int i = 0; i < n; ++i) {
    const bool inA = i % 2 == 0;
    pts[4 * i] = float(inA ? 1.0 - 0.1 * uniform(s) : 1.2 + 0.8 * uniform(s));
    pts[4 * i + 1] = float(0.02 + 0.96 * uniform(s));
    pts[4 * i + 2] = float(0.02 + 0.96 * uniform(s));
    randomNormal(s, &nrm[4 * i]);
  }
  const auto leaky = h.draw(*gpuVol, pts, nrm, ShWindow::kNone, true, false);
  const auto sealed = h.draw(*gpuVol, pts, nrm, ShWindow::kNone, true, true);
  ASSERT_TRUE(h.error.empty()) << h.error;
  double leakA = 0.0, sealedA = 0.0, sealedB = 0.0;
  for (int i = 0; i < n; ++i) {
    const double l = (leaky[4 * i] + leaky[4 * i + 1] + leaky[4 * i + 2]) / 3.0;
    const double e = (sealed[4 * i] + sealed[4 * i + 1] + sealed[4 * i + 2]) / 3.0;
    if (i % 2 == 0) {
      leakA = std::max(leakA, l);
      sealedA = std::max(sealedA, e);
    } else {
      sealedB += e / (n / 2);
    }
  }
  std::printf(
      "two rooms on the GPU: max E in A beside the wall %.4f (hardware trilinear), %.4f "
      "(sealed); mean E in B %.3f\n",
      leakA, sealedA, sealedB);
  EXPECT_GT(leakA, 0.5);
  EXPECT_EQ(sealedA, 0.0);
  EXPECT_GT(sealedB, 1.0);
  IrradianceEval how;
  how.wallTest = true;
  EXPECT_LT(compare(vol, pts, nrm, sealed, how).first, 1e-3);
}

}  // namespace
}  // namespace glcave::vlf
