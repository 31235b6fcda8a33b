// What the dynamic-object passes (dynamic_shadow.h, dynamic_reflection.h; docs/vlf-dynamic.md)
// share: their GL entry points (loaded from the caller's loader, as GlVlfRenderer's
// createInCurrentContext), the static VLF scene uploaded for receiver and mirror passes (triangles,
// texel layout, materials, irradiance, the emitters' static visibility), the caller's dynamic
// objects (triangle meshes with a model matrix and a per-object visibility switch), the GL state
// the passes change (saved and put back), and a headless EGL context for tests and benches.
// Everything draws into the context current and the framebuffer bound by the caller.
#pragma once

#include <GL/glcorearb.h>

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vlfplugin/image.h"
#include "vlfplugin/irradiance_volume_gl.h"
#include "vlfplugin/vlf_file.h"

namespace glcave::vlf {

#define VLF_DYN_GL_FUNCS(X)                                    \
  X(PFNGLGETSTRINGPROC, GetString)                             \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                         \
  X(PFNGLGETBOOLEANVPROC, GetBooleanv)                         \
  X(PFNGLGETFLOATVPROC, GetFloatv)                             \
  X(PFNGLGETERRORPROC, GetError)                               \
  X(PFNGLISENABLEDPROC, IsEnabled)                             \
  X(PFNGLENABLEPROC, Enable)                                   \
  X(PFNGLDISABLEPROC, Disable)                                 \
  X(PFNGLGENTEXTURESPROC, GenTextures)                         \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                   \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                         \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                           \
  X(PFNGLTEXIMAGE3DPROC, TexImage3D)                           \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                     \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                     \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                         \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                 \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)           \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                 \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)       \
  X(PFNGLFRAMEBUFFERTEXTURELAYERPROC, FramebufferTextureLayer) \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer) \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)   \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)               \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)         \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)               \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)         \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                 \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                         \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                           \
  X(PFNGLREADPIXELSPROC, ReadPixels)                           \
  X(PFNGLVIEWPORTPROC, Viewport)                               \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                     \
  X(PFNGLCLEARBUFFERFIPROC, ClearBufferfi)                     \
  X(PFNGLCLEARBUFFERIVPROC, ClearBufferiv)                     \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                             \
  X(PFNGLDEPTHMASKPROC, DepthMask)                             \
  X(PFNGLCOLORMASKPROC, ColorMask)                             \
  X(PFNGLSTENCILFUNCPROC, StencilFunc)                         \
  X(PFNGLSTENCILOPPROC, StencilOp)                             \
  X(PFNGLSTENCILMASKPROC, StencilMask)                         \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)             \
  X(PFNGLFRONTFACEPROC, FrontFace)                             \
  X(PFNGLCULLFACEPROC, CullFace)                               \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                     \
  X(PFNGLCREATESHADERPROC, CreateShader)                       \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                       \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                     \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                         \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)               \
  X(PFNGLDELETESHADERPROC, DeleteShader)                       \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                     \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                     \
  X(PFNGLATTACHSHADERPROC, AttachShader)                       \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                         \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)             \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)           \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                             \
  X(PFNGLUNIFORM1IVPROC, Uniform1iv)                           \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                           \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                             \
  X(PFNGLUNIFORM2IPROC, Uniform2i)                             \
  X(PFNGLUNIFORM2FVPROC, Uniform2fv)                           \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                             \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                           \
  X(PFNGLUNIFORM4FVPROC, Uniform4fv)                           \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                             \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)               \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)           \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                 \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                           \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                     \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                           \
  X(PFNGLBUFFERDATAPROC, BufferData)                           \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)         \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)       \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                           \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                       \
  X(PFNGLFINISHPROC, Finish)

struct DynGl {
#define VLF_DYN_DECLARE(type, name) type name = nullptr;
  VLF_DYN_GL_FUNCS(VLF_DYN_DECLARE)
#undef VLF_DYN_DECLARE
  // Loads every entry point through loader ("glFoo" names); false with *error naming the first
  // one missing.
  bool load(void* (*loader)(const char*), std::string* error);
  // Programs from GLSL 3.30 core sources (the #version line is added); 0 and a one-line *error.
  GLuint program(const std::string& vertex, const std::string& fragment, std::string* error);
  // A nearest-sampled, edge-clamped 2D texture.
  GLuint texture(GLint internal, int w, int h, GLenum format, GLenum type, const void* data);
  void bindTexture(GLuint program, const char* name, int unit, GLenum target, GLuint texture);
};

// How the caller's framebuffer holds radiance: sRGB-encoded as GlVlfRenderer::draw writes it
// (the default), or linear.
enum class FramebufferEncoding { Srgb, Linear };

// The per-object switch (the paper's CAVE case): drawn directly (HMD, desktop) or seen only in
// its shadows and reflections (a CAVE participant's own body, which they see for real).
enum class DynamicVisibility { Direct, ShadowsAndReflectionsOnly };

// A caller's dynamic object: any triangle mesh (object space), counter-clockwise = front.
struct DynamicMesh {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;  // 3 per triangle
  // Optional, one per position (object space): the irradiance-lit shading's normals. Absent (or
  // of another size) they are the area-weighted face normals around each vertex.
  std::vector<glm::vec3> normals{};
};
// An axis-aligned box with 24 vertices (4 per face) and flat face normals: the lit box.
DynamicMesh makeLitBoxMesh(glm::vec3 lo, glm::vec3 hi);
// An axis-aligned box, outward counter-clockwise faces (tests, bench, demos).
DynamicMesh makeBoxMesh(glm::vec3 lo, glm::vec3 hi);
// A flat quad (two triangles) a b c d, counter-clockwise seen from its front.
DynamicMesh makeQuadMesh(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d);

struct DynamicObjectDesc {
  DynamicMesh mesh;
  glm::mat4 worldFromObject{1.0f};
  // Outgoing radiance of the object's surface (linear RGB, constant over it: the passes need
  // *a* shading; the SH irradiance volume is the scene's shading of a character).
  glm::vec3 radiance{0.5f};
  DynamicVisibility visibility = DynamicVisibility::Direct;
  bool castsShadow = true;
  bool reflected = true;
  // Lit by the SH irradiance volume set with DynamicScene::setIrradianceVolume (every pass, the
  // mirrors' too): radiance = albedo x E(p, n) / pi per fragment, E evaluated at the fragment's
  // world position and normal (irradianceVolume() of kIrradianceVolumeGlsl). Without a volume
  // set, or false: the constant `radiance` above.
  bool irradianceLit = false;
  glm::vec3 albedo{0.5f};
};

// The camera of one draw: eye, target, up and vertical field of view from `camera` (its
// width/height are replaced by the viewport's), near/far as the caller's projection.
struct DynamicView {
  Camera camera;
  double nearPlane = 0.05, farPlane = 1000.0;
  FramebufferEncoding encoding = FramebufferEncoding::Srgb;
};

class DynamicScene {
 public:
  // Uploads the static scene of `data` into the context current now (entry points through
  // `loader`). nullptr with a one-line *error (missing entry point, GLSL, GL error). GL state is
  // put back as found.
  static std::unique_ptr<DynamicScene> createInCurrentContext(const VlfData& data,
                                                              void* (*loader)(const char*),
                                                              std::string* error);
  ~DynamicScene();  // with the same context current
  int addObject(const DynamicObjectDesc& desc);
  DynamicObjectDesc& object(int id) { return objects_[size_t(id)].desc; }
  const DynamicObjectDesc& object(int id) const { return objects_[size_t(id)].desc; }
  size_t objectCount() const { return objects_.size(); }
  // Draws the objects whose visibility is Direct into the bound framebuffer at the current
  // viewport, depth-tested (GL_LESS) and writing depth.
  bool drawDirect(const DynamicView& view, std::string* error);
  // Replaces object `id`'s mesh (a skinned character every frame): its buffers are filled again
  // (GL_DYNAMIC_DRAW). Indices past the mesh are dropped as in addObject.
  void updateMesh(int id, DynamicMesh mesh);
  // The volume lighting objects with irradianceLit (nullptr: none); it must outlive its use. Its
  // textures go to units kIrradianceUnit..kIrradianceUnit + 8 when an object is drawn lit, which
  // SavedState does not put back (units 0-7 only).
  static constexpr int kIrradianceUnit = 16;
  void setIrradianceVolume(const GlIrradianceVolume* volume, ShWindow window, bool clampZero) {
    volume_ = volume, window_ = window, clampZero_ = clampZero;
  }

  const VlfData& data() const { return data_; }
  DynGl& gl() { return gl_; }

  // --- for the passes (dynamic_shadow.cpp, dynamic_reflection.cpp) ---
  struct GpuObject {
    DynamicObjectDesc desc;
    GLuint vao = 0, vbo = 0, ibo = 0;
    GLsizei indexCount = 0;
    GLuint nbo = 0;  // normals (location 1)
  };
  const std::vector<GpuObject>& gpuObjects() const { return objects_; }
  // World-space corners of the bounding boxes of the objects matching `filter`.
  std::vector<glm::vec3> worldCorners(bool (*filter)(const DynamicObjectDesc&)) const;
  // The static scene: non-indexed triangles (location 0 position, 1 barycentric (b1, b2), 2
  // triangle id), drawn per triangle range.
  GLuint staticVao() const { return staticVao_; }
  GLuint emptyVao() const { return emptyVao_; }
  // Textures of the GLSL in kStaticCommon (bound by bindStatic to firstUnit + 0..3 and + 6).
  void bindStatic(GLuint program, int firstUnit);
  // The object program: `objectModel`, `viewProjection`, `clipPlane`, `radiance` uniforms.
  GLuint objectProgram() const { return objectProgram_; }
  void drawObject(const GpuObject& o, GLuint program) const;

  // The GL state the passes change, put back as found.
  struct SavedState {
    static constexpr int kUnits = 8;
    GLint program, vao, arrayBuffer, activeTexture, drawFbo, readFbo, renderbuffer;
    GLint viewport[4], tex2d[kUnits], texArray[kUnits], texCube[kUnits];
    GLboolean depthTest, stencilTest, blend, cull, scissor, depthMask, polygonOffset, clip0;
    GLboolean colorMask[4];
    GLint depthFunc, stencilFunc, stencilRef, stencilValueMask, stencilWriteMask, stencilFail,
        stencilZFail, stencilZPass, srcRgb, dstRgb, srcAlpha, dstAlpha, frontFace, cullMode;
    GLfloat offsetFactor, offsetUnits;
  };
  std::unique_ptr<SavedState> saveState();
  void restoreState(const SavedState& s);

 private:
  DynamicScene() = default;
  bool upload(std::string* error);
  DynGl gl_;
  VlfData data_;
  std::vector<GpuObject> objects_;
  GLuint staticVao_ = 0, staticVbo_ = 0, emptyVao_ = 0;
  GLuint texTriInfo_ = 0, texMaterials_ = 0, texIrradiance_ = 0, texFactor_ = 0;
  GLuint texTexelColour_ = 0;  // per texel Kd, Le (kStaticCommon's texelColour), unit first + 6
  bool perTexelColour_ = false;
  GLuint objectProgram_ = 0;
  const GlIrradianceVolume* volume_ = nullptr;
  ShWindow window_ = ShWindow::kNone;
  bool clampZero_ = true;
  void fillBuffers(GpuObject* o);
};

// GLSL shared by receiver and mirror passes: the texel of a triangle's barycentrics exactly as
// TexelLayout::texelOf, the baked irradiance and emitter factors, materials, sRGB coding.
extern const char* const kDynStaticCommon;
// The static scene's vertex shader (worldTransform: identity or a mirror matrix; clipPlane
// gives gl_ClipDistance[0] from the untransformed world position).
extern const char* const kDynStaticVertex;

// A headless OpenGL 3.3 core context (Mesa's EGL surfaceless platform), current on this thread
// from create() on; for tests and benchmarks, which then draw as a host would.
class HeadlessGl {
 public:
  static std::unique_ptr<HeadlessGl> create(std::string* error);
  ~HeadlessGl();
  static void* loader(const char* name);  // eglGetProcAddress
 private:
  HeadlessGl() = default;
  void* dpy_ = nullptr;
  void* ctx_ = nullptr;
};

// An offscreen target of a caller: RGBA32F colour + depth24/stencil8 (tests, bench).
struct FloatTarget {
  GLuint fbo = 0, color = 0, depthStencil = 0;
  int width = 0, height = 0;
  bool create(DynGl& gl, int w, int h, std::string* error);
  void destroy(DynGl& gl);
  // Rows top to bottom (as RgbImage), the raw framebuffer values (sRGB-coded if so drawn).
  RgbImage read(DynGl& gl) const;
};

}  // namespace glcave::vlf
