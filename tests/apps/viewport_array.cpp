// viewport_array: viewport arrays and per-index scissor tests (GL 4.1, ARB_viewport_array)
// drawn into a window-sized framebuffer object and onto the window, for
// tests/e2e/viewport_array.sh (a wall of another size maps every index; slave/wall_view.h).
// Built twice: viewport_array (GLX, desktop GL) and, with VIEWPORT_ARRAY_GLES,
// viewport_array_gles (EGL, OpenGL ES 3.2 with OES_viewport_array: the same calls by their OES
// names, glEnableiOES / glDisableiOES, GLSL ES 3.20).
//
//   viewport_array[_gles] SIZE [FRAMES [MS_PER_FRAME]]
//
// A SIZE x SIZE window (SIZE a multiple of 128; every rectangle below is in 1/128ths of it, so
// a 256 window draws exactly what a wall maps a 128 one's frame onto), a compatibility context
// and GLSL 4.10 (GLX) or GLES 3.2 (EGL). One program draws a square through a geometry shader that
// sends it to viewports 0-3 (gl_ViewportIndex = the invocation), each in its own colour. Every
// frame:
//  1. into a framebuffer object of an RGBA8 texture of the window's size allocated without
//     pixels (a screen-sized image): viewports set by glViewportIndexedf (0),
//     glViewportIndexedfv (1) and glViewportArrayv (2, 3); scissors by glScissorArrayv (0),
//     glScissorIndexed (1) and glScissorIndexedv (3); the scissor test on for indices 1 and 3
//     alone (glEnablei), the square drawn; then index 0's test alone on for a clear (a clear
//     is scissored by index 0);
//  2. onto the window: the texture over the whole window (index 0's viewport set alone after
//     a glViewport of another size), then the square again in four other viewports, the
//     scissor test on for every index (glEnable) but index 2 (glDisablei).
// Sleeps MS_PER_FRAME (default 20) after each swap. Exit 0 after FRAMES (default 10) swaps, 2
// on a bad argument, 1 when a shader fails, GL reports an error or the framebuffer is
// incomplete.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#ifdef VIEWPORT_ARRAY_GLES
#include <EGL/egl.h>
#include <GLES3/gl32.h>

#include "gles_window.h"
#define GLSL_HEADER \
  "#version 320 es\n#extension GL_OES_viewport_array : require\nprecision highp float;\n"
#define ENTRY(type, name) reinterpret_cast<type>(eglGetProcAddress(#name "OES"))
#else
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include "gl_shader.h"
#include "glx_window.h"
#define GLSL_HEADER "#version 410\n"
#define ENTRY(type, name) static_cast<type>(&name)
#endif

namespace {

using ViewportIndexedf = void (*)(GLuint, GLfloat, GLfloat, GLfloat, GLfloat);
using ViewportIndexedfv = void (*)(GLuint, const GLfloat*);
using ViewportArrayv = void (*)(GLuint, GLsizei, const GLfloat*);
using ScissorIndexed = void (*)(GLuint, GLint, GLint, GLsizei, GLsizei);
using ScissorIndexedv = void (*)(GLuint, const GLint*);
using ScissorArrayv = void (*)(GLuint, GLsizei, const GLint*);
using Enablei = void (*)(GLenum, GLuint);
constexpr GLenum kMaxViewports = 0x825B;  // GL_MAX_VIEWPORTS(_OES)

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "viewport_array: %s\n", what);
  std::exit(1);
}

void check(const char* where, int f) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    std::fprintf(stderr, "viewport_array: GL error 0x%04X %s in frame %d\n", e, where, f);
    std::exit(1);
  }
}

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("viewport_array", type, src);
}

GLuint program(const char* vs, const char* gs, const char* fs) {
  GLuint p = glCreateProgram();
  glAttachShader(p, shader(GL_VERTEX_SHADER, vs));
  if (gs) glAttachShader(p, shader(GL_GEOMETRY_SHADER, gs));
  glAttachShader(p, shader(GL_FRAGMENT_SHADER, fs));
  glBindAttribLocation(p, 0, "pos");
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) die("a program does not link");
  return p;
}

const char* kVs = GLSL_HEADER R"(
in vec2 pos;
out vec2 uv;
void main() {
  uv = pos * 0.5 + 0.5;
  gl_Position = vec4(pos, 0.0, 1.0);
})";
// The square to viewports 0-3, one invocation each.
const char* kGs = GLSL_HEADER R"(
layout(triangles, invocations = 4) in;
layout(triangle_strip, max_vertices = 3) out;
uniform vec3 colours[4];
flat out vec3 colour;
void main() {
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[i].gl_Position;
    gl_ViewportIndex = gl_InvocationID;
    colour = colours[gl_InvocationID];
    EmitVertex();
  }
  EndPrimitive();
})";
const char* kFlatFs = GLSL_HEADER R"(
flat in vec3 colour;
out vec4 frag;
void main() { frag = vec4(colour, 1.0); })";
const char* kTexFs = GLSL_HEADER R"(
in vec2 uv;
uniform sampler2D image;
out vec4 frag;
void main() { frag = texture(image, uv); })";

}  // namespace

int main(int argc, char** argv) {
  const int size = argc > 1 ? std::atoi(argv[1]) : 0;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 10;
  const int ms = argc > 3 ? std::atoi(argv[3]) : 20;
  if (size < 128 || size % 128 != 0 || size > 1024 || frames <= 0 || ms < 0) {
    std::fprintf(stderr,
                 "usage: viewport_array SIZE [FRAMES [MS_PER_FRAME]] (SIZE 128, 256, ... 1024; "
                 "FRAMES positive)\n");
    return 2;
  }
  const float u = float(size) / 128;  // one 128th of the window, in pixels
#ifdef VIEWPORT_ARRAY_GLES
  gles_app::Window w("viewport_array_gles", 3, 2, size);
#else
  const glx_window::Opened w = glx_window::open("viewport_array", size, false, false);
  GLXContext ctx = glx_window::makeCurrent("viewport_array", w);
#endif
  const auto glViewportIndexedf_ = ENTRY(ViewportIndexedf, glViewportIndexedf);
  const auto glViewportIndexedfv_ = ENTRY(ViewportIndexedfv, glViewportIndexedfv);
  const auto glViewportArrayv_ = ENTRY(ViewportArrayv, glViewportArrayv);
  const auto glScissorIndexed_ = ENTRY(ScissorIndexed, glScissorIndexed);
  const auto glScissorIndexedv_ = ENTRY(ScissorIndexedv, glScissorIndexedv);
  const auto glScissorArrayv_ = ENTRY(ScissorArrayv, glScissorArrayv);
  const auto glEnablei_ = ENTRY(Enablei, glEnablei);
  const auto glDisablei_ = ENTRY(Enablei, glDisablei);
#ifdef VIEWPORT_ARRAY_GLES
  if (!glViewportIndexedf_ || !glViewportIndexedfv_ || !glViewportArrayv_ || !glScissorIndexed_ ||
      !glScissorIndexedv_ || !glScissorArrayv_ || !glEnablei_ || !glDisablei_)
    die("GL lacks the viewport array or indexed enable calls");
#endif
  GLint max_viewports = 0;
  glGetIntegerv(kMaxViewports, &max_viewports);
  if (max_viewports < 4) die("GL has fewer than 4 viewports (GL 4.1 / ARB_viewport_array)");

  const GLuint squares = program(kVs, kGs, kFlatFs), image = program(kVs, nullptr, kTexFs);
  const GLint colours = glGetUniformLocation(squares, "colours");
  // A square of half the viewport's width and height, in its middle (edges on whole pixels).
  const float quad[] = {-0.5f, -0.5f, 0.5f, -0.5f, -0.5f, 0.5f, 0.5f, 0.5f};
  const float full[] = {-1, -1, 1, -1, -1, 1, 1, 1};
  GLuint vao = 0, vbo[2] = {0, 0};
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(2, vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo[0]);
  glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, vbo[1]);
  glBufferData(GL_ARRAY_BUFFER, sizeof full, full, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  auto geometry = [&](int which) {
    glBindBuffer(GL_ARRAY_BUFFER, vbo[which]);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  };

  GLuint tex = 0, fb = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, size, size, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glGenFramebuffers(1, &fb);
  glBindFramebuffer(GL_FRAMEBUFFER, fb);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    die("the framebuffer object is incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check("setting up", 0);

  for (int f = 0; f < frames; ++f) {
    // 1. The framebuffer object.
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glViewport(0, 0, size, size);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(0.25f, 0.25f, 0.25f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glViewportIndexedf_(0, 8 * u, 8 * u, 48 * u, 48 * u);
    const float v1[4] = {64 * u, 0, 64 * u, 32 * u};
    glViewportIndexedfv_(1, v1);
    const float v23[8] = {0, 64 * u, 32 * u, 64 * u, 72 * u, 72 * u, 48 * u, 48 * u};
    glViewportArrayv_(2, 2, v23);
    const GLint s0[4] = {0, 0, int(16 * u), int(16 * u)};
    glScissorArrayv_(0, 1, s0);
    glScissorIndexed_(1, int(64 * u), int(8 * u), int(24 * u), int(24 * u));
    const GLint s3[4] = {int(96 * u), int(80 * u), int(32 * u), int(16 * u)};
    glScissorIndexedv_(3, s3);
    glEnablei_(GL_SCISSOR_TEST, 1);
    glEnablei_(GL_SCISSOR_TEST, 3);
    glUseProgram(squares);
    const float c1[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0};
    glUniform3fv(colours, 4, c1);
    geometry(0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glEnablei_(GL_SCISSOR_TEST, 0);  // a clear: index 0's scissor alone
    glClearColor(1, 0, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    check("drawing into the framebuffer object", f);

    // 2. The window.
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, size / 2, size / 2);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glViewportIndexedf_(0, 0, 0, float(size), float(size));
    glUseProgram(image);
    glBindTexture(GL_TEXTURE_2D, tex);
    geometry(1);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    const float v[16] = {0,      96 * u, 32 * u, 32 * u, 32 * u, 96 * u, 32 * u, 32 * u,
                         64 * u, 96 * u, 32 * u, 32 * u, 96 * u, 96 * u, 32 * u, 32 * u};
    glViewportArrayv_(0, 4, v);
    glScissor(0, int(108 * u), size, int(8 * u));
    const GLint s[8] = {int(40 * u), int(96 * u), int(8 * u),  int(32 * u),
                        int(96 * u), int(96 * u), int(16 * u), int(16 * u)};
    glScissorArrayv_(1, 1, s);
    glScissorIndexedv_(3, s + 4);
    glEnable(GL_SCISSOR_TEST);
    glDisablei_(GL_SCISSOR_TEST, 2);
    glUseProgram(squares);
    const float c2[12] = {0, 1, 1, 1, 0.5f, 0, 0.5f, 0, 1, 1, 1, 1};
    glUniform3fv(colours, 4, c2);
    geometry(0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisable(GL_SCISSOR_TEST);
    check("drawing onto the window", f);
#ifdef VIEWPORT_ARRAY_GLES
    w.swap();
#else
    glXSwapBuffers(w.dpy, w.win);
#endif
    if (ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  }
#ifndef VIEWPORT_ARRAY_GLES
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
#endif
  return 0;
}
