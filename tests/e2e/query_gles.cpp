// query_gles: occlusion queries and conditional rendering in an OpenGL ES 2.0 program through
// their extension spellings, for tests/e2e/query_cases.sh (issue 3): glGenQueriesEXT,
// glBeginQueryEXT, glEndQueryEXT, glDeleteQueriesEXT, glGetQueryObjectuivEXT
// (GL_EXT_occlusion_query_boolean, GL_ANY_SAMPLES_PASSED_EXT) and glBeginConditionalRenderNV /
// glEndConditionalRenderNV (GL_NV_conditional_render), all from eglGetProcAddress.
//
//   query_gles same-frame|prev-frame [FRAMES]
// The scene of tests/e2e/cond_render: a grey occluder (depth written) that slides off the
// hidden box in frames where f % 10 >= 5, a query on the hidden and one on the visible box
// (colour and depth writes off), then, depth test off, a red square inside a conditional
// render on the hidden box's query and a green one on the visible box's. prev-frame: the
// conditional renders use the queries of the frame before (two sets, ping-pong). In frame 12
// the visible query is deleted and generated again.
//
// 64x64 EGL window with a depth buffer, GLES 2.0 context. Exit 0 after FRAMES swaps, 2 on a
// bad argument, 1 when GLES lacks an extension, glGetError reports an error or a query
// result is not what the scene makes it.
#include <EGL/egl.h>
#include <GLES2/gl2.h>
#include <GLES2/gl2ext.h>
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../apps/gl_shader.h"

namespace {

constexpr const char* kName = "query_gles";
constexpr int kSize = 64;

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", kName, what.c_str());
  std::exit(1);
}

PFNGLGENQUERIESEXTPROC genQueries;
PFNGLDELETEQUERIESEXTPROC deleteQueries;
PFNGLBEGINQUERYEXTPROC beginQuery;
PFNGLENDQUERYEXTPROC endQuery;
PFNGLGETQUERYOBJECTUIVEXTPROC getQueryObjectuiv;
PFNGLBEGINCONDITIONALRENDERNVPROC beginConditionalRender;
PFNGLENDCONDITIONALRENDERNVPROC endConditionalRender;

template <class F>
void load(F& f, const char* name) {
  f = reinterpret_cast<F>(eglGetProcAddress(name));
  if (!f) die(std::string("eglGetProcAddress(") + name + ") is null");
}

bool hasExtension(const char* name) {
  const char* all = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
  if (!all) return false;
  const size_t n = std::strlen(name);
  for (const char* p = std::strstr(all, name); p; p = std::strstr(p + n, name))
    if ((p == all || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("query_gles", type, src);
}

GLint g_color = -1;

// A square x0..x1, y0..y1 at depth z in colour (r, g, b), from the bound vertex buffer's four
// corners of the unit square (attribute 0) scaled in the vertex shader.
GLint g_rect = -1;
void quad(float x0, float y0, float x1, float y1, float z, float r, float g, float b) {
  glUniform4f(g_rect, x0, y0, x1 - x0, y1 - y0);
  glVertexAttrib1f(1, z);
  glUniform4f(g_color, r, g, b, 1.0f);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

bool occluded(int f) {
  return f % 10 < 5;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: query_gles same-frame|prev-frame [FRAMES]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "%s: FRAMES must be a positive number, not '%s'\n", kName, argv[2]);
    return 2;
  }
  if (mode != "same-frame" && mode != "prev-frame") {
    std::fprintf(stderr, "%s: unknown mode '%s'; modes: same-frame prev-frame\n", kName,
                 mode.c_str());
    return 2;
  }
  const bool prev = mode == "prev-frame";

  Display* x = XOpenDisplay(nullptr);
  if (!x) die("cannot open the X display");
  ::Window win = XCreateSimpleWindow(x, DefaultRootWindow(x), 0, 0, kSize, kSize, 0, 0, 0);
  XMapWindow(x, win);
  EGLDisplay dpy = eglGetDisplay(reinterpret_cast<EGLNativeDisplayType>(x));
  if (!eglInitialize(dpy, nullptr, nullptr)) die("eglInitialize failed");
  const EGLint attrs[] = {EGL_SURFACE_TYPE,
                          EGL_WINDOW_BIT,
                          EGL_RENDERABLE_TYPE,
                          EGL_OPENGL_ES2_BIT,
                          EGL_RED_SIZE,
                          8,
                          EGL_GREEN_SIZE,
                          8,
                          EGL_BLUE_SIZE,
                          8,
                          EGL_ALPHA_SIZE,
                          8,
                          EGL_DEPTH_SIZE,
                          24,
                          EGL_NONE};
  EGLConfig cfg;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, attrs, &cfg, 1, &n) || n < 1)
    die("no GLES 2 RGBA8 EGL config with a depth buffer");
  EGLSurface surf =
      eglCreateWindowSurface(dpy, cfg, static_cast<EGLNativeWindowType>(win), nullptr);
  eglBindAPI(EGL_OPENGL_ES_API);
  const EGLint ctx_attrs[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attrs);
  if (surf == EGL_NO_SURFACE || ctx == EGL_NO_CONTEXT)
    die("cannot create the EGL surface or a GLES 2.0 context");
  eglMakeCurrent(dpy, surf, surf, ctx);
  glViewport(0, 0, kSize, kSize);
  if (!hasExtension("GL_EXT_occlusion_query_boolean"))
    die("GLES lacks GL_EXT_occlusion_query_boolean");
  if (!hasExtension("GL_NV_conditional_render")) die("GLES lacks GL_NV_conditional_render");
  load(genQueries, "glGenQueriesEXT");
  load(deleteQueries, "glDeleteQueriesEXT");
  load(beginQuery, "glBeginQueryEXT");
  load(endQuery, "glEndQueryEXT");
  load(getQueryObjectuiv, "glGetQueryObjectuivEXT");
  load(beginConditionalRender, "glBeginConditionalRenderNV");
  load(endConditionalRender, "glEndConditionalRenderNV");

  const char* vs =
      "#version 100\n"
      "attribute vec2 corner; attribute float z; uniform vec4 rect;\n"
      "void main() { gl_Position = vec4(rect.xy + corner * rect.zw, z, 1.0); }\n";
  const char* fs =
      "#version 100\n"
      "precision mediump float; uniform vec4 color;\n"
      "void main() { gl_FragColor = color; }\n";
  GLuint prog = glCreateProgram();
  glAttachShader(prog, shader(GL_VERTEX_SHADER, vs));
  glAttachShader(prog, shader(GL_FRAGMENT_SHADER, fs));
  glBindAttribLocation(prog, 0, "corner");
  glBindAttribLocation(prog, 1, "z");
  glLinkProgram(prog);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) die("the program does not link");
  glUseProgram(prog);
  g_rect = glGetUniformLocation(prog, "rect");
  g_color = glGetUniformLocation(prog, "color");
  GLuint vbo = 0;
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  const float corners[] = {0, 0, 1, 0, 0, 1, 1, 1};
  glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glDepthFunc(GL_LESS);

  // [set][0]: hidden, [set][1]: visible. Same-frame mode uses set 0 only.
  GLuint q[2][2];
  genQueries(2, q[0]);
  genQueries(2, q[1]);
  for (int f = 0; f < frames; ++f) {
    const int set = prev ? f % 2 : 0;
    if (f == 12) {  // a query deleted and generated again
      deleteQueries(1, &q[set][1]);
      genQueries(1, &q[set][1]);
    }
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClearDepthf(1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    const float dy = occluded(f) ? 0.0f : -1.2f;
    quad(-0.9f, -0.6f + dy, -0.1f, 0.6f + dy, -0.2f, 0.5f, 0.5f, 0.5f);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    beginQuery(GL_ANY_SAMPLES_PASSED_EXT, q[set][0]);
    quad(-0.8f, -0.4f, -0.2f, 0.4f, 0.5f, 1, 1, 1);
    endQuery(GL_ANY_SAMPLES_PASSED_EXT);
    beginQuery(GL_ANY_SAMPLES_PASSED_EXT, q[set][1]);
    quad(0.2f, -0.4f, 0.8f, 0.4f, 0.5f, 1, 1, 1);
    endQuery(GL_ANY_SAMPLES_PASSED_EXT);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    const int use = prev ? 1 - set : 0;
    if (!prev || f > 0) {
      beginConditionalRender(q[use][0], GL_QUERY_WAIT_NV);
      quad(-0.7f, -0.3f, -0.3f, 0.3f, 0.0f, 1, 0, 0);
      endConditionalRender();
      beginConditionalRender(q[use][1], GL_QUERY_WAIT_NV);
      quad(0.3f, -0.3f, 0.7f, 0.3f, 0.0f, 0, 1, 0);
      endConditionalRender();
    }
    GLuint hidden = 0, visible = 0;
    getQueryObjectuiv(q[set][0], GL_QUERY_RESULT_EXT, &hidden);
    getQueryObjectuiv(q[set][1], GL_QUERY_RESULT_EXT, &visible);
    if ((hidden == 0) != occluded(f) || visible == 0) {
      std::fprintf(stderr, "%s: frame %d: hidden box passed %u, visible box %u\n", kName, f, hidden,
                   visible);
      return 1;
    }
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "%s: GL error 0x%04X in frame %d of %s\n", kName, e, f, mode.c_str());
      return 1;
    }
    eglSwapBuffers(dpy, surf);
  }
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, ctx);
  eglDestroySurface(dpy, surf);
  eglTerminate(dpy);
  XDestroyWindow(x, win);
  XCloseDisplay(x);
  return 0;
}
