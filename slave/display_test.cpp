// Display back ends against Mesa llvmpipe: every test creates a real GL context and fails,
// with the back end's reason, when it cannot (no silent skips).
#define GL_GLEXT_PROTOTYPES  // declarations for decltype only; GL comes from getProcAddress
#include <GL/gl.h>
#include <GL/glext.h>
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <string>

#include "slave/display.h"

namespace glcave::slave {
namespace {

// The GL entry points the tests call, from the display under test.
// clang-format off
#define TEST_GL_FUNCTIONS(X) \
  X(glClearColor) \
  X(glClear) \
  X(glGetString) \
  X(glGetIntegerv) \
  X(glGetError) \
  X(glViewport) \
  X(glBegin) \
  X(glEnd) \
  X(glColor3f) \
  X(glVertex2f) \
  X(glTexCoord2f) \
  X(glNewList) \
  X(glEndList) \
  X(glCallList) \
  X(glGenLists) \
  X(glDisable) \
  X(glEnable) \
  X(glGenTextures) \
  X(glBindTexture) \
  X(glTexImage2D) \
  X(glTexParameteri) \
  X(glIsTexture) \
  X(glGetTexLevelParameteriv) \
  X(glPixelStorei) \
  X(glGenBuffers) \
  X(glBindBuffer) \
  X(glBufferData) \
  X(glCreateShader) \
  X(glShaderSource) \
  X(glCompileShader) \
  X(glGetShaderiv) \
  X(glGetShaderInfoLog) \
  X(glCreateProgram) \
  X(glAttachShader) \
  X(glBindAttribLocation) \
  X(glLinkProgram) \
  X(glGetProgramiv) \
  X(glUseProgram) \
  X(glEnableVertexAttribArray) \
  X(glVertexAttribPointer) \
  X(glDrawArrays) \
  X(glGenFramebuffers) \
  X(glBindFramebuffer) \
  X(glFramebufferTexture2D) \
  X(glCheckFramebufferStatus)
// clang-format on

struct Gl {
#define DECLARE(name) decltype(&::name) name = nullptr;
  TEST_GL_FUNCTIONS(DECLARE)
#undef DECLARE
  // Entry points absent from GLES 2 (fixed function) stay null there.
  void load(Display& d) {
#define LOAD(name) name = reinterpret_cast<decltype(&::name)>(d.getProcAddress(#name));
    TEST_GL_FUNCTIONS(LOAD)
#undef LOAD
  }
};

struct Variant {
  const char* label;
  const char* backend;
  const char* platform;
  const char* framebuffer0;
};

DisplayConfig configFor(const Variant& v, int width = 64, int height = 48) {
  DisplayConfig c;
  c.backend = v.backend;
  c.egl_platform = v.platform;
  c.egl_framebuffer0 = v.framebuffer0;
  c.width = width;
  c.height = height;
  return c;
}

std::array<int, 4> pixel(const Image& image, int x, int y) {  // y counts from the top row
  const uint8_t* p = &image.rgba[(size_t(y) * size_t(image.width) + size_t(x)) * 4];
  return {p[0], p[1], p[2], p[3]};
}

#define EXPECT_PIXEL(image, x, y, r, g, b, a)                                               \
  do {                                                                                      \
    auto px_ = pixel(image, x, y);                                                          \
    std::array<int, 4> want_{r, g, b, a};                                                   \
    for (int c_ = 0; c_ < 4; ++c_)                                                          \
      EXPECT_NEAR(px_[c_], want_[c_], 1)                                                    \
          << "pixel (" << (x) << ", " << (y) << ") channel " << c_ << ": " << px_[0] << "," \
          << px_[1] << "," << px_[2] << "," << px_[3];                                      \
  } while (0)

class DisplayTest : public ::testing::TestWithParam<Variant> {
 protected:
  void SetUp() override {
    std::string error;
    display_ = Display::create(configFor(GetParam()), &error);
    ASSERT_NE(display_, nullptr) << "no GL context: " << error;
    gl_.load(*display_);
  }

  void clearTo(float r, float g, float b) {
    gl_.glClearColor(r, g, b, 1);
    gl_.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  }

  GLuint compile(GLenum type, const char* source) {
    GLuint s = gl_.glCreateShader(type);
    gl_.glShaderSource(s, 1, &source, nullptr);
    gl_.glCompileShader(s);
    GLint ok = 0;
    gl_.glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    char log[1024] = "";
    if (!ok) gl_.glGetShaderInfoLog(s, sizeof log, nullptr, log);
    EXPECT_TRUE(ok) << log;
    return s;
  }

  std::unique_ptr<Display> display_;
  Gl gl_;
};

TEST_P(DisplayTest, CreatesACompatibilityContext) {
  EXPECT_EQ(display_->width(), 64);
  EXPECT_EQ(display_->height(), 48);
  const char* version = reinterpret_cast<const char*>(gl_.glGetString(GL_VERSION));
  ASSERT_NE(version, nullptr);
  EXPECT_NE(std::strncmp(version, "OpenGL ES", 9), 0) << version;
  EXPECT_NE(std::strstr(version, "Compatibility"), nullptr) << version;
  GLint viewport[4] = {};
  gl_.glGetIntegerv(GL_VIEWPORT, viewport);
  EXPECT_EQ(viewport[2], 64);
  EXPECT_EQ(viewport[3], 48);
  GLint bound = -1;
  gl_.glGetIntegerv(GL_FRAMEBUFFER_BINDING, &bound);
  EXPECT_EQ(GLuint(bound), display_->defaultFramebuffer());
  if (std::string(GetParam().framebuffer0) == "fbo")
    EXPECT_NE(display_->defaultFramebuffer(), 0u);
  else
    EXPECT_EQ(display_->defaultFramebuffer(), 0u);
}

TEST_P(DisplayTest, ClearReadsBackTopRowFirst) {
  clearTo(0.2f, 0.4f, 0.6f);
  Image frame = display_->readFrame();
  ASSERT_EQ(frame.width, 64);
  ASSERT_EQ(frame.height, 48);
  ASSERT_EQ(frame.rgba.size(), 64u * 48 * 4);
  EXPECT_PIXEL(frame, 0, 0, 51, 102, 153, 255);
  EXPECT_PIXEL(frame, 63, 47, 51, 102, 153, 255);
  EXPECT_EQ(gl_.glGetError(), GLenum(GL_NO_ERROR));
}

// Lower-left half triangle in red, from glBegin/glEnd and again from a display list.
TEST_P(DisplayTest, FixedFunctionTriangleAndDisplayList) {
  for (bool list : {false, true}) {
    clearTo(0, 0, 1);
    GLuint id = 0;
    if (list) {
      id = gl_.glGenLists(1);
      gl_.glNewList(id, GL_COMPILE);
    }
    gl_.glBegin(GL_TRIANGLES);
    gl_.glColor3f(1, 0, 0);
    gl_.glVertex2f(-1, -1);
    gl_.glVertex2f(1, -1);
    gl_.glVertex2f(-1, 1);
    gl_.glEnd();
    if (list) {
      gl_.glEndList();
      gl_.glCallList(id);
    }
    Image frame = display_->readFrame();
    SCOPED_TRACE(list ? "display list" : "immediate mode");
    EXPECT_PIXEL(frame, 4, 43, 255, 0, 0, 255);  // near the bottom-left corner
    EXPECT_PIXEL(frame, 59, 4, 0, 0, 255, 255);  // near the top-right corner
  }
  EXPECT_EQ(gl_.glGetError(), GLenum(GL_NO_ERROR));
}

// Upper-right half triangle in green from a VBO and a GLSL 1.20 program.
TEST_P(DisplayTest, VboAndGlsl120Triangle) {
  GLuint vs = compile(GL_VERTEX_SHADER,
                      "#version 120\nattribute vec2 pos;\n"
                      "void main() { gl_Position = vec4(pos, 0.0, 1.0); }\n");
  GLuint fs = compile(GL_FRAGMENT_SHADER,
                      "#version 120\nvoid main() { gl_FragColor = vec4(0.0, 1.0, 0.0, 1.0); }\n");
  GLuint program = gl_.glCreateProgram();
  gl_.glAttachShader(program, vs);
  gl_.glAttachShader(program, fs);
  gl_.glBindAttribLocation(program, 0, "pos");
  gl_.glLinkProgram(program);
  GLint linked = 0;
  gl_.glGetProgramiv(program, GL_LINK_STATUS, &linked);
  ASSERT_TRUE(linked);
  const float vertices[] = {1, 1, -1, 1, 1, -1};
  GLuint vbo = 0;
  gl_.glGenBuffers(1, &vbo);
  gl_.glBindBuffer(GL_ARRAY_BUFFER, vbo);
  gl_.glBufferData(GL_ARRAY_BUFFER, sizeof vertices, vertices, GL_STATIC_DRAW);
  gl_.glEnableVertexAttribArray(0);
  gl_.glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl_.glUseProgram(program);
  clearTo(0.5f, 0.5f, 0.5f);
  gl_.glDrawArrays(GL_TRIANGLES, 0, 3);
  Image frame = display_->readFrame();
  EXPECT_PIXEL(frame, 59, 4, 0, 255, 0, 255);      // top right: triangle
  EXPECT_PIXEL(frame, 4, 43, 128, 128, 128, 255);  // bottom left: clear colour
  EXPECT_EQ(gl_.glGetError(), GLenum(GL_NO_ERROR));
}

TEST_P(DisplayTest, ResizeChangesTheFrameSize) {
  ASSERT_TRUE(display_->resize(200, 100)) << display_->lastError();
  EXPECT_EQ(display_->width(), 200);
  EXPECT_EQ(display_->height(), 100);
  gl_.glViewport(0, 0, 200, 100);
  clearTo(1, 1, 0);
  Image frame = display_->readFrame();
  ASSERT_EQ(frame.width, 200);
  ASSERT_EQ(frame.height, 100);
  EXPECT_PIXEL(frame, 0, 0, 255, 255, 0, 255);
  EXPECT_PIXEL(frame, 199, 99, 255, 255, 0, 255);
  EXPECT_FALSE(display_->resize(0, 10));
  EXPECT_NE(display_->lastError().find(display_->name()), std::string::npos);
  EXPECT_EQ(gl_.glGetError(), GLenum(GL_NO_ERROR));
}

// readFrame reads framebuffer 0 whatever the program has bound, and leaves its state alone.
TEST_P(DisplayTest, ReadFrameRestoresTheProgramsState) {
  clearTo(0, 1, 0);
  GLuint tex = 0, fbo = 0;
  gl_.glGenTextures(1, &tex);
  gl_.glBindTexture(GL_TEXTURE_2D, tex);
  gl_.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 8, 8, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  gl_.glGenFramebuffers(1, &fbo);
  gl_.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl_.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
  ASSERT_EQ(gl_.glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
  clearTo(1, 0, 0);  // into the program's FBO, not framebuffer 0
  gl_.glPixelStorei(GL_PACK_ALIGNMENT, 8);
  Image frame = display_->readFrame();
  EXPECT_PIXEL(frame, 10, 10, 0, 255, 0, 255);
  GLint v = 0;
  gl_.glGetIntegerv(GL_PACK_ALIGNMENT, &v);
  EXPECT_EQ(v, 8);
  gl_.glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &v);
  EXPECT_EQ(GLuint(v), fbo);
  gl_.glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &v);
  EXPECT_EQ(GLuint(v), fbo);
  gl_.glGetIntegerv(GL_READ_BUFFER, &v);
  EXPECT_EQ(v, GL_COLOR_ATTACHMENT0);
  EXPECT_EQ(gl_.glGetError(), GLenum(GL_NO_ERROR));
}

// A texture made in context 0 is sampled in a context created to share with it.
TEST_P(DisplayTest, SharedContextSeesTheTexture) {
  const uint8_t texel[4] = {10, 200, 30, 255};
  GLuint tex = 0;
  gl_.glGenTextures(1, &tex);
  gl_.glBindTexture(GL_TEXTURE_2D, tex);
  gl_.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, texel);
  gl_.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl_.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);

  int shared = display_->createContext(0);
  ASSERT_GE(shared, 1) << display_->lastError();
  ASSERT_TRUE(display_->makeCurrent(shared)) << display_->lastError();
  EXPECT_TRUE(gl_.glIsTexture(tex));
  gl_.glBindTexture(GL_TEXTURE_2D, tex);
  GLint width = 0;
  gl_.glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &width);
  EXPECT_EQ(width, 1);
  clearTo(0, 0, 0);
  gl_.glEnable(GL_TEXTURE_2D);
  gl_.glBegin(GL_QUADS);
  gl_.glColor3f(1, 1, 1);
  gl_.glTexCoord2f(0, 0), gl_.glVertex2f(-1, -1);
  gl_.glTexCoord2f(1, 0), gl_.glVertex2f(1, -1);
  gl_.glTexCoord2f(1, 1), gl_.glVertex2f(1, 1);
  gl_.glTexCoord2f(0, 1), gl_.glVertex2f(-1, 1);
  gl_.glEnd();
  Image frame = display_->readFrame();
  EXPECT_PIXEL(frame, 32, 24, 10, 200, 30, 255);
  EXPECT_EQ(gl_.glGetError(), GLenum(GL_NO_ERROR));

  // Back in context 0, framebuffer 0 is the same drawable on EGL: it shows what context 1
  // drew. OSMesa (gallium, Mesa 22.3) gives each context its own colour buffer behind the
  // one client buffer; this pins that documented difference (docs/slave-display.md).
  ASSERT_TRUE(display_->makeCurrent(0)) << display_->lastError();
  if (std::string(display_->name()) == "osmesa") {
    EXPECT_PIXEL(display_->readFrame(), 32, 24, 0, 0, 0, 0);
  } else {
    EXPECT_PIXEL(display_->readFrame(), 32, 24, 10, 200, 30, 255);
  }

  // A context that shares nothing does not see it (the FBO path shares everything).
  int alone = display_->createContext(-1);
  ASSERT_GE(alone, 1) << display_->lastError();
  ASSERT_TRUE(display_->makeCurrent(alone)) << display_->lastError();
  if (display_->defaultFramebuffer() == 0) {
    EXPECT_FALSE(gl_.glIsTexture(tex));
  }
  display_->destroyContext(alone);
  display_->destroyContext(shared);
  ASSERT_TRUE(display_->makeCurrent(0)) << display_->lastError();
  EXPECT_FALSE(display_->makeCurrent(shared));
  EXPECT_NE(display_->lastError().find("no context"), std::string::npos);
}

TEST_P(DisplayTest, SwapKeepsTheFrame) {
  clearTo(0, 0, 1);
  display_->swap();
  EXPECT_PIXEL(display_->readFrame(), 1, 1, 0, 0, 255, 255);
}

INSTANTIATE_TEST_SUITE_P(
    Backends, DisplayTest,
    ::testing::Values(Variant{"egl_surfaceless_pbuffer", "egl", "surfaceless", "pbuffer"},
                      Variant{"egl_surfaceless_fbo", "egl", "surfaceless", "fbo"},
                      Variant{"egl_device_pbuffer", "egl", "device", "pbuffer"},
                      Variant{"osmesa", "osmesa", "auto", "auto"}),
    [](const ::testing::TestParamInfo<Variant>& p) { return std::string(p.param.label); });

// GLES on EGL: es2gears-like programs.
class GlesTest : public ::testing::TestWithParam<std::tuple<int, const char*>> {};

TEST_P(GlesTest, ClearsAndReadsBack) {
  DisplayConfig c;
  c.gles_version = std::get<0>(GetParam());
  c.egl_framebuffer0 = std::get<1>(GetParam());
  c.width = 32;
  c.height = 16;
  std::string error;
  auto display = Display::create(c, &error);
  ASSERT_NE(display, nullptr) << "no GLES context: " << error;
  Gl gl;
  gl.load(*display);
  const char* version = reinterpret_cast<const char*>(gl.glGetString(GL_VERSION));
  ASSERT_NE(version, nullptr);
  EXPECT_EQ(std::strncmp(version, "OpenGL ES ", 10), 0) << version;
  EXPECT_GE(version[10] - '0', c.gles_version) << version;
  gl.glClearColor(1, 0, 1, 1);
  gl.glClear(GL_COLOR_BUFFER_BIT);
  Image frame = display->readFrame();
  ASSERT_EQ(frame.width, 32);
  ASSERT_EQ(frame.height, 16);
  EXPECT_PIXEL(frame, 0, 0, 255, 0, 255, 255);
  EXPECT_PIXEL(frame, 31, 15, 255, 0, 255, 255);
  EXPECT_EQ(gl.glGetError(), GLenum(GL_NO_ERROR));
}

INSTANTIATE_TEST_SUITE_P(
    Egl, GlesTest, ::testing::Combine(::testing::Values(2, 3), ::testing::Values("pbuffer", "fbo")),
    [](const auto& p) {
      return "gles" + std::to_string(std::get<0>(p.param)) + "_" + std::get<1>(p.param);
    });

// The default configuration: EGL, surfaceless platform, a pbuffer as framebuffer 0.
TEST(DisplayFactory, DefaultsGiveEglWithAPbuffer) {
  std::string error;
  auto display = Display::create(DisplayConfig{}, &error);
  ASSERT_NE(display, nullptr) << "no GL context: " << error;
  EXPECT_STREQ(display->name(), "egl");
  EXPECT_EQ(display->defaultFramebuffer(), 0u);
  EXPECT_EQ(display->readFrame().width, 640);
  EXPECT_EQ(display->readFrame().height, 480);
}

TEST(DisplayFactory, RejectsUnknownBackEndAndBadOptions) {
  std::string error;
  DisplayConfig c;
  c.backend = "vulkan";
  EXPECT_EQ(Display::create(c, &error), nullptr);
  // (", glfw" follows when the window back end is built.)
  EXPECT_EQ(error.rfind("display: unknown back end 'vulkan' (known: egl, osmesa", 0), 0u) << error;
  c.backend = "osmesa";
  c.gles_version = 2;
  EXPECT_EQ(Display::create(c, &error), nullptr);
  EXPECT_EQ(error.rfind("osmesa: ", 0), 0u) << error;
  c.backend = "egl";
  c.gles_version = 0;
  c.egl_platform = "wayland";
  EXPECT_EQ(Display::create(c, &error), nullptr);
  EXPECT_EQ(error.rfind("egl: ", 0), 0u) << error;
}

}  // namespace
}  // namespace glcave::slave
