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
out vec4 colour;
)";
const char* kFragmentMain = R"(
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec3 p = texelFetch(points, px, 0).xyz;
  vec3 n = texelFetch(normals, px, 0).xyz;
  colour = vec4(irradianceVolume(p, n), 1.0);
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

  Context ctx;
  ASSERT_TRUE(ctx.error.empty()) << ctx.error;
  Gl gl;
#define T_LOAD(type, name)                                 \
  gl.name = reinterpret_cast<type>(eglLoader("gl" #name)); \
  ASSERT_TRUE(gl.name) << "gl" #name;
  T_GL_FUNCS(T_LOAD)
#undef T_LOAD
  auto gpuVol = GlIrradianceVolume::upload(vol, eglLoader, &error);
  ASSERT_TRUE(gpuVol) << error;
  EXPECT_EQ(gpuVol->gpuBytes(), vol.bytes());

  // 64 x 64 points: uniform in the volume's box grown by a tenth (the clamped faces), normals
  // uniform on the sphere, plus the box's corners.
  const int W = 64, H = 64;
  std::vector<float> pts(W * H * 4, 1.0f), nrm(W * H * 4, 0.0f);
  uint64_t s = 99;
  auto u = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) * (1.0 / 9007199254740992.0);
  };
  const glm::dvec3 ext = vol.hi - vol.lo;
  for (int i = 0; i < W * H; ++i) {
    glm::dvec3 p = vol.lo - 0.1 * ext + glm::dvec3(u(), u(), u()) * 1.2 * ext;
    if (i < 8)
      p = glm::dvec3(i & 1 ? vol.hi.x : vol.lo.x, i & 2 ? vol.hi.y : vol.lo.y,
                     i & 4 ? vol.hi.z : vol.lo.z);
    const double z = 2.0 * u() - 1.0, phi = 2.0 * std::numbers::pi * u();
    const double r = std::sqrt(1.0 - z * z);
    for (int c = 0; c < 3; ++c) pts[4 * i + c] = float(p[c]);
    nrm[4 * i] = float(r * std::cos(phi));
    nrm[4 * i + 1] = float(r * std::sin(phi));
    nrm[4 * i + 2] = float(z);
  }

  std::string log;
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, kVertex, &log);
  ASSERT_TRUE(vs) << log;
  const GLuint fs =
      compile(gl, GL_FRAGMENT_SHADER,
              std::string(kFragmentHead) + kIrradianceVolumeGlsl + kFragmentMain, &log);
  ASSERT_TRUE(fs) << log;
  const GLuint prog = gl.CreateProgram();
  gl.AttachShader(prog, vs);
  gl.AttachShader(prog, fs);
  gl.LinkProgram(prog);
  GLint linked = 0;
  gl.GetProgramiv(prog, GL_LINK_STATUS, &linked);
  ASSERT_TRUE(linked);
  GLuint vao = 0, fbo = 0;
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.ActiveTexture(GL_TEXTURE0);
  const GLuint target = floatTexture(gl, W, H, nullptr);
  gl.GenFramebuffers(1, &fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target, 0);
  ASSERT_EQ(gl.CheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
  gl.ActiveTexture(GL_TEXTURE0);
  const GLuint ptTex = floatTexture(gl, W, H, pts.data());
  gl.ActiveTexture(GL_TEXTURE1);
  const GLuint nTex = floatTexture(gl, W, H, nrm.data());
  (void)ptTex;
  (void)nTex;
  gl.UseProgram(prog);
  gl.Uniform1i(gl.GetUniformLocation(prog, "points"), 0);
  gl.Uniform1i(gl.GetUniformLocation(prog, "normals"), 1);
  gl.Viewport(0, 0, W, H);

  for (ShWindow w : {ShWindow::kNone, ShWindow::kLanczos}) {
    for (bool clamp : {true, false}) {
      gpuVol->bind(prog, 2, w, clamp);
      gl.DrawArrays(GL_TRIANGLES, 0, 3);
      std::vector<float> out(W * H * 4);
      gl.ReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, out.data());
      ASSERT_EQ(gl.GetError(), GLenum(GL_NO_ERROR));
      IrradianceEval how;
      how.window = w;
      how.clampZero = clamp;
      std::vector<glm::dvec3> cpu(W * H);
      double meanAbs = 0.0;
      for (int i = 0; i < W * H; ++i) {
        cpu[i] = evalIrradianceVolume(vol, glm::dvec3(pts[4 * i], pts[4 * i + 1], pts[4 * i + 2]),
                                      glm::dvec3(nrm[4 * i], nrm[4 * i + 1], nrm[4 * i + 2]), how);
        meanAbs += (std::abs(cpu[i].x) + std::abs(cpu[i].y) + std::abs(cpu[i].z)) / 3.0;
      }
      meanAbs /= W * H;
      double worst = 0.0;
      int zeros = 0;
      for (int i = 0; i < W * H; ++i) {
        zeros += cpu[i] == glm::dvec3(0.0);
        for (int c = 0; c < 3; ++c) {
          const double rel = std::abs(double(out[4 * i + c]) - cpu[i][c]) /
                             std::max(std::abs(cpu[i][c]), 0.01 * meanAbs);
          worst = std::max(worst, rel);
        }
      }
      std::printf(
          "GL (%s) vs CPU, window %s, clamp %d: worst relative difference %.3g over %d "
          "points (mean |E| %.3g, %d all-zero)\n",
          reinterpret_cast<const char*>(gl.GetString(GL_RENDERER)), shWindowName(w), int(clamp),
          worst, W * H, meanAbs, zeros);
      EXPECT_GT(meanAbs, 0.01);
      EXPECT_LT(worst, 1e-3);
    }
  }
  gpuVol.reset();
}

}  // namespace
}  // namespace glcave::vlf
