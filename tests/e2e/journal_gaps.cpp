// journal_gaps: programs whose state a late joiner could not rebuild from the state journal
// before issue 9's gaps were closed; tests/e2e/journal_gaps.sh records each, replays it from
// a later frame (the frames before only feeding the journal) and compares with the master.
//
//   journal_gaps MODE [FRAMES]   MODE:
//   orphan-buffer  a vertex array whose buffers (vertices given after the pointer, a sub-range
//                  rewritten, indices) are deleted in frame 0 while it is not bound: GL keeps
//                  their storage for the vertex array, drawn with every frame.
//   list-scopes    display lists that leave a glPushMatrix / glPushAttrib open and lists that
//                  pop them later: a scale pushed by a call in frame 1 lasts until a call pops
//                  it in frame 20; lighting enabled inside a glPushAttrib(GL_ENABLE_BIT) of
//                  frame 2 until a list pops it in frame 24; every frame a list pushes and
//                  translates and another pops around the drawing; in frame 3 one
//                  glCallLists pushes an attribute scope and a matrix, pops the attribute
//                  scope and leaves the matrix pushed (rotated) until frame 27 pops it.
//   share-group    a texture, a buffer and a display list made in context 1; context 2,
//                  sharing its objects, is made and current, context 1 is destroyed, and
//                  context 2 draws with them every frame (issue 9 gap b).
//   int-targets    frame 0 draws into an RGBA8UI texture (glTexStorage2D), an R32I
//                  renderbuffer and a STENCIL_INDEX8 texture of one framebuffer; every frame
//                  copies the renderbuffer into a texture and draws all three onto the window
//                  (their pixels come from the journal's read-back: issue 9 gap c).
//   more-targets   frame 0 draws into a 1D texture, both layers of a 1D array (RGBA8), a
//                  STENCIL_INDEX8 renderbuffer, a 4-sample RGBA8UI renderbuffer and both
//                  layers of a 4-sample 2D multisample array; every frame draws through that
//                  stencil into a texture, resolves the samples into two others, and shows
//                  all five on the window.
//   copy-targets   before frame 0: a picture drawn on the window copied into a texture by
//                  glCopyTexImage2D, into part of another by glCopyTexSubImage2D and into
//                  the default texture (none bound) by glCopyTexImage2D, a
//                  framebuffer texture drawn into and copied by glCopyImageSubData into a
//                  texture never attached, an RG32UI texture drawn into and copied block
//                  for texel into a DXT1 texture by glCopyImageSubData, and
//                  STENCIL_INDEX1, STENCIL_INDEX4 and STENCIL_INDEX16 renderbuffers drawn
//                  into; every frame draws through the three stencils into three textures
//                  and shows all eight on the window.
//
// 64x64 GLX window, the picture changing every frame. Exit 0 after FRAMES swaps, 2 on a bad
// argument, 1 when GL lacks what the mode needs or glGetError reports an error.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../apps/gl_shader.h"
#include "../apps/glx_window.h"

namespace {

constexpr int kSize = 64;
Display* g_dpy = nullptr;
Window g_win = 0;
GLXContext g_ctx = nullptr;
GLXFBConfig g_cfg = nullptr;

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "journal_gaps: %s\n", what);
  std::exit(1);
}

void openWindow() {
  const glx_window::Opened w = glx_window::open("journal_gaps", kSize, true, false);
  g_dpy = w.dpy;
  g_win = w.win;
  g_ctx = glXCreateNewContext(g_dpy, w.cfg, GLX_RGBA_TYPE, nullptr, True);  // compatibility
  if (!g_ctx) die("cannot create a GL context");
  glXMakeCurrent(g_dpy, g_win, g_ctx);
  g_cfg = w.cfg;
  glViewport(0, 0, kSize, kSize);
}

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("journal_gaps", type, src);
}

GLuint program(const char* vs, const char* fs) {
  GLuint p = glCreateProgram();
  glAttachShader(p, shader(GL_VERTEX_SHADER, vs));
  glAttachShader(p, shader(GL_FRAGMENT_SHADER, fs));
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) die("a program does not link");
  return p;
}

// A buffer deleted while a vertex array that is not bound holds it (issue 9 gap f).
struct OrphanBuffer {
  GLuint vao = 0, prog = 0;
  GLint offset = -1;
  void setup() {
    const char* vs =
        "#version 330\n"
        "layout(location = 0) in vec2 pos; layout(location = 1) in vec3 color;\n"
        "uniform vec2 offset; out vec3 c;\n"
        "void main() { c = color; gl_Position = vec4(pos + offset, 0.0, 1.0); }\n";
    const char* fs =
        "#version 330\n"
        "in vec3 c; out vec4 o; void main() { o = vec4(c, 1.0); }\n";
    prog = program(vs, fs);
    offset = glGetUniformLocation(prog, "offset");
    GLuint bufs[3];
    glGenBuffers(3, bufs);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    // Positions: the pointer first, the data after it, then a sub-range rewritten.
    glBindBuffer(GL_ARRAY_BUFFER, bufs[0]);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    const float pos[] = {-0.6f, -0.6f, 0.6f, -0.6f, 0.6f, 0.6f, -0.6f, 0.6f};
    glBufferData(GL_ARRAY_BUFFER, sizeof pos, pos, GL_STATIC_DRAW);
    const float moved[] = {0.9f, 0.9f};
    glBufferSubData(GL_ARRAY_BUFFER, 4 * sizeof(float), sizeof moved, moved);
    // Colours through a vertex buffer binding (GL 4.3), their data uploaded after it too.
    glBindVertexBuffer(1, bufs[1], 0, 3 * sizeof(float));
    glVertexAttribFormat(1, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexAttribBinding(1, 1);
    glEnableVertexAttribArray(1);
    const float col[] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0};
    glBindBuffer(GL_ARRAY_BUFFER, bufs[1]);
    glBufferData(GL_ARRAY_BUFFER, sizeof col, col, GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, bufs[2]);
    const GLubyte idx[] = {0, 1, 2, 0, 2, 3};
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, sizeof idx, idx, GL_STATIC_DRAW);
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glDeleteBuffers(3, bufs);  // the vertex array keeps them
  }
  void frame(int f) {
    glClearColor(0.1f, 0.1f, 0.1f + 0.02f * static_cast<float>(f % 20), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(prog);
    glUniform2f(offset, 0.01f * static_cast<float>(f % 30) - 0.15f, 0);
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_BYTE, nullptr);
    glBindVertexArray(0);
    glUseProgram(0);
  }
};

// Display lists whose calls cross push/pop scopes (issue 9 gap a).
struct ListScopes {
  enum : GLuint { kPushScale = 1, kPop, kPushMove, kPopAttrib, kQuad, kCrossPush, kCrossPop };
  void setup() {
    glNewList(kPushScale, GL_COMPILE);
    glPushMatrix();
    glScalef(0.5f, 0.5f, 1);
    glEndList();
    glNewList(kPop, GL_COMPILE);
    glPopMatrix();
    glEndList();
    glNewList(kPushMove, GL_COMPILE);
    glPushMatrix();
    glTranslatef(0.3f, 0.2f, 0);
    glEndList();
    glNewList(kPopAttrib, GL_COMPILE);
    glColor3f(0.2f, 0.9f, 0.4f);
    glPopAttrib();
    glEndList();
    glNewList(kCrossPush, GL_COMPILE);  // scopes of both kinds, crossing within one call
    glPushAttrib(GL_ENABLE_BIT);
    glDisable(GL_LIGHT0);
    glPushMatrix();
    glRotatef(20, 0, 0, 1);
    glEndList();
    glNewList(kCrossPop, GL_COMPILE);
    glPopAttrib();
    glTranslatef(0.1f, 0, 0);
    glEndList();
    glNewList(kQuad, GL_COMPILE);
    glBegin(GL_QUADS);
    glNormal3f(0, 0, 1);
    glVertex2f(-0.5f, -0.5f);
    glVertex2f(0.5f, -0.5f);
    glVertex2f(0.5f, 0.5f);
    glVertex2f(-0.5f, 0.5f);
    glEnd();
    glEndList();
    const float diffuse[] = {1, 0.6f, 0.2f, 1};
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    glEnable(GL_LIGHT0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
  }
  void frame(int f) {
    if (f == 1) glCallList(kPushScale);  // open until frame 20
    if (f == 2) {
      glPushAttrib(GL_ENABLE_BIT);  // popped by a list in frame 24
      glEnable(GL_LIGHTING);
    }
    if (f == 3) {
      const GLuint cross[] = {kCrossPush, kCrossPop};
      glCallLists(2, GL_UNSIGNED_INT, cross);
    }
    if (f == 27) glPopMatrix();
    if (f == 20) glCallList(kPop);
    if (f == 24) glCallList(kPopAttrib);
    glClearColor(0.05f * static_cast<float>(f % 10), 0.1f, 0.2f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glColor3f(0.9f, 0.3f, 0.3f);
    glPushMatrix();
    glRotatef(static_cast<float>(f) * 7.0f, 0, 0, 1);
    glCallList(kQuad);
    glPopMatrix();
    glCallList(kPushMove);  // pushed by one list, popped by another
    glRotatef(static_cast<float>(f) * -5.0f, 0, 0, 1);
    glScalef(0.3f, 0.3f, 1);
    glCallList(kQuad);
    glCallList(kPop);
  }
};

// Objects made in a context that is gone, used by the one sharing them (issue 9 gap b).
struct ShareGroup {
  GLuint tex = 0, vbo = 0, list = 0;
  void setup() {
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    const GLubyte px[] = {255, 40, 40, 255, 40, 255, 40, 255, 40, 40, 255, 255, 250, 250, 40, 255};
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 2, 2, 0, GL_RGBA, GL_UNSIGNED_BYTE, px);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    const float v[] = {-0.7f, -0.7f, 0, 0, 0.7f, -0.7f, 1, 0, 0.7f, 0.7f, 1, 1, -0.7f, 0.7f, 0, 1};
    glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STATIC_DRAW);
    list = glGenLists(1);
    glNewList(list, GL_COMPILE);
    glRotatef(15, 0, 0, 1);
    glEndList();
    // The second context shares them; the first goes.
    GLXContext second = glXCreateNewContext(g_dpy, g_cfg, GLX_RGBA_TYPE, g_ctx, True);
    if (!second) die("cannot create a sharing context");
    glXMakeCurrent(g_dpy, g_win, second);
    glXDestroyContext(g_dpy, g_ctx);
    g_ctx = second;
    glViewport(0, 0, kSize, kSize);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glVertexPointer(2, GL_FLOAT, 16, nullptr);
    glTexCoordPointer(2, GL_FLOAT, 16, reinterpret_cast<const void*>(8));
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glBindTexture(GL_TEXTURE_2D, tex);
    glEnable(GL_TEXTURE_2D);
  }
  void frame(int f) {
    glClearColor(0.1f, 0.02f * static_cast<float>(f % 25), 0.2f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glLoadIdentity();
    glCallList(list);
    glTranslatef(0.01f * static_cast<float>(f % 20), 0, 0);
    glDrawArrays(GL_TRIANGLE_FAN, 0, 4);
  }
};

// Integer and stencil render targets drawn once (issue 9 gap c).
struct IntTargets {
  static constexpr int kT = 32;
  GLuint fb = 0, utex = 0, stex = 0, rb = 0, icopy = 0, show = 0, vao = 0;
  GLint shift = -1;
  static void nearest(GLuint t) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  void setup() {
    // A triangle strip over the whole target from gl_VertexID: no buffers.
    const char* vs =
        "#version 430\n"
        "out vec2 uv;\n"
        "void main() { vec2 p = vec2(gl_VertexID & 1, gl_VertexID >> 1);\n"
        "  uv = p; gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }\n";
    const char* draw_fs =
        "#version 430\n"
        "in vec2 uv; layout(location = 0) out uvec4 o0; layout(location = 1) out ivec4 o1;\n"
        "void main() { o0 = uvec4(uv * 250.0, 77u, 200u);\n"
        "  o1 = ivec4(int(uv.x * 40.0) - int(uv.y * 90.0) - 7, 0, 0, 0); }\n";
    const char* show_fs =
        "#version 430\n"
        "in vec2 uv; out vec4 o; uniform vec2 shift;\n"
        "layout(binding = 0) uniform usampler2D u; layout(binding = 1) uniform isampler2D i;\n"
        "layout(binding = 2) uniform usampler2D s;\n"
        "void main() { ivec2 t = ivec2(fract(uv + shift) * 32.0);\n"
        "  uvec4 a = texelFetch(u, t, 0); int b = texelFetch(i, t, 0).r;\n"
        "  uint c = texelFetch(s, t, 0).r;\n"
        "  o = vec4(vec2(a.rg) / 255.0, float(b + 100) / 200.0, float(c) / 255.0); }\n";
    GLuint draw = program(vs, draw_fs);
    show = program(vs, show_fs);
    shift = glGetUniformLocation(show, "shift");
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    GLuint t[3];
    glGenTextures(3, t);
    utex = t[0];
    stex = t[1];
    icopy = t[2];
    nearest(utex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8UI, kT, kT);
    nearest(stex);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_STENCIL_INDEX8, kT, kT);
    nearest(icopy);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32I, kT, kT);
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_R32I, kT, kT);
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, utex, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, rb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_TEXTURE_2D, stex, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      die("the integer and stencil framebuffer is not complete");
    const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, bufs);
    glViewport(0, 0, kT, kT);
    const GLuint zero[] = {5, 6, 7, 8};
    const GLint minus[] = {-50, 0, 0, 0};
    glClearBufferuiv(GL_COLOR, 0, zero);
    glClearBufferiv(GL_COLOR, 1, minus);
    glClearStencil(3);
    glClear(GL_STENCIL_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0x5A, 0xFF);
    glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
    glUseProgram(draw);
    glDrawArrays(GL_TRIANGLES, 0, 3);  // half of it: the other half keeps the clear values
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
  }
  void frame(int f) {
    glCopyImageSubData(rb, GL_RENDERBUFFER, 0, 0, 0, 0, icopy, GL_TEXTURE_2D, 0, 0, 0, 0, kT, kT,
                       1);
    glClearColor(0.2f, 0.1f, 0.02f * static_cast<float>(f % 30), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(show);
    glUniform2f(shift, 0.03f * static_cast<float>(f % 33), 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, utex);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, icopy);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, stex);
    glActiveTexture(GL_TEXTURE0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// 1D, 1D-array, stencil-only and multisampled integer render targets drawn once (issue 9).
struct MoreTargets {
  static constexpr int kT = 32;
  GLuint tex1d = 0, tex1da = 0, srb = 0, msi = 0, scol = 0, mres = 0, msa = 0, mares = 0;
  GLuint fb_s = 0, fb_m = 0, fb_r = 0, fb_a = 0, fb_ar = 0, fill = 0, show = 0, vao = 0;
  GLint fill_k = -1, show_shift = -1;
  void setup() {
    const char* vs =
        "#version 430\n"
        "out vec2 uv;\n"
        "void main() { vec2 p = vec2(gl_VertexID & 1, gl_VertexID >> 1);\n"
        "  uv = p; gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }\n";
    const char* fill_fs =
        "#version 430\n"
        "in vec2 uv; out vec4 o; uniform float k;\n"
        "void main() { o = vec4(uv.x, k, 1.0 - uv.x * k, 0.8); }\n";
    const char* uint_fs =
        "#version 430\n"
        "in vec2 uv; out uvec4 o;\n"
        "void main() { o = uvec4(uv * 240.0, 33u, 250u); }\n";
    const char* show_fs =
        "#version 430\n"
        "in vec2 uv; out vec4 o; uniform vec2 shift;\n"
        "layout(binding = 0) uniform sampler1D a; layout(binding = 1) uniform sampler1DArray b;\n"
        "layout(binding = 2) uniform sampler2D s; layout(binding = 3) uniform usampler2D m;\n"
        "layout(binding = 4) uniform sampler2D r;\n"
        "void main() { vec2 q = fract(uv + shift); ivec2 t = ivec2(q * 32.0);\n"
        "  vec4 x = texelFetch(a, t.x, 0); vec4 y = texelFetch(b, ivec2(t.x, t.y & 1), 0);\n"
        "  vec4 z = texelFetch(s, t, 0); uvec4 w = texelFetch(m, t, 0);\n"
        "  vec4 v = texelFetch(r, ivec2(q * vec2(64.0, 32.0)), 0);\n"
        "  o = q.y < 0.2 ? x : q.y < 0.4 ? y : q.y < 0.6 ? z : q.y < 0.8 ? vec4(w) / 255.0 : v; "
        "}\n";
    fill = program(vs, fill_fs);
    fill_k = glGetUniformLocation(fill, "k");
    GLuint draw_uint = program(vs, uint_fs);
    show = program(vs, show_fs);
    show_shift = glGetUniformLocation(show, "shift");
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    GLuint t[6];
    glGenTextures(6, t);
    msa = t[4];
    mares = t[5];
    glBindTexture(GL_TEXTURE_2D_MULTISAMPLE_ARRAY, msa);
    glTexStorage3DMultisample(GL_TEXTURE_2D_MULTISAMPLE_ARRAY, 4, GL_RGBA8, kT, kT, 2, GL_TRUE);
    glBindTexture(GL_TEXTURE_2D, mares);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, 2 * kT, kT);
    tex1d = t[0];
    tex1da = t[1];
    scol = t[2];
    mres = t[3];
    glBindTexture(GL_TEXTURE_1D, tex1d);
    glTexStorage1D(GL_TEXTURE_1D, 1, GL_RGBA8, kT);
    glBindTexture(GL_TEXTURE_1D_ARRAY, tex1da);
    glTexStorage2D(GL_TEXTURE_1D_ARRAY, 1, GL_RGBA8, kT, 2);
    glBindTexture(GL_TEXTURE_2D, scol);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, kT, kT);
    glBindTexture(GL_TEXTURE_2D, mres);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8UI, kT, kT);
    GLuint r[2];
    glGenRenderbuffers(2, r);
    srb = r[0];
    msi = r[1];
    glBindRenderbuffer(GL_RENDERBUFFER, srb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_STENCIL_INDEX8, kT, kT);
    glBindRenderbuffer(GL_RENDERBUFFER, msi);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8UI, kT, kT);
    GLuint fb[7];
    glGenFramebuffers(7, fb);
    fb_a = fb[5];
    fb_ar = fb[6];
    fb_s = fb[2];
    fb_m = fb[3];
    fb_r = fb[4];
    auto complete = [](const char* what) {
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) die(what);
    };
    glUseProgram(fill);
    // The 1D texture and the two layers of the 1D array: half of each drawn, half cleared.
    glBindFramebuffer(GL_FRAMEBUFFER, fb[0]);
    glFramebufferTexture1D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_1D, tex1d, 0);
    complete("the 1D framebuffer is not complete");
    glViewport(0, 0, kT, 1);
    glClearColor(0.9f, 0.1f, 0.4f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUniform1f(fill_k, 0.25f);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, fb[1]);
    for (int layer = 0; layer < 2; ++layer) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, tex1da, 0, layer);
      complete("the 1D array framebuffer is not complete");
      glClearColor(0.1f, 0.7f, 0.2f * static_cast<float>(layer + 1), 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glUniform1f(fill_k, 0.5f + 0.3f * static_cast<float>(layer));
      glDrawArrays(layer ? GL_TRIANGLE_STRIP : GL_TRIANGLES, 0, layer ? 4 : 3);
    }
    // The two layers of the 2D multisample array: a triangle's edges hold mixed samples.
    glViewport(0, 0, kT, kT);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_a);
    for (int layer = 0; layer < 2; ++layer) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, msa, 0, layer);
      complete("the multisample array framebuffer is not complete");
      glClearColor(0.3f * static_cast<float>(layer), 0.2f, 0.6f, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glUniform1f(fill_k, 0.9f - 0.5f * static_cast<float>(layer));
      glDrawArrays(GL_TRIANGLES, layer, 3);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fb_ar);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mares, 0);
    complete("the multisample array resolve framebuffer is not complete");
    // The stencil-only renderbuffer: 3 cleared, 0x5A where a triangle was drawn.
    glBindFramebuffer(GL_FRAMEBUFFER, fb_s);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, scol, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, srb);
    complete("the stencil framebuffer is not complete");
    glClearStencil(3);
    glClear(GL_STENCIL_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0x5A, 0xFF);
    glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDrawArrays(GL_TRIANGLES, 1, 3);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glDisable(GL_STENCIL_TEST);
    // The multisampled integer renderbuffer, resolved into mres every frame.
    glBindFramebuffer(GL_FRAMEBUFFER, fb_m);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msi);
    complete("the multisampled integer framebuffer is not complete");
    const GLuint five[] = {5, 60, 70, 255};
    glClearBufferuiv(GL_COLOR, 0, five);
    glUseProgram(draw_uint);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_r);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mres, 0);
    complete("the resolve framebuffer is not complete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
    glStencilFunc(GL_EQUAL, 0x5A, 0xFF);
  }
  void frame(int f) {
    // Through the frame-1 stencil into scol, and the frame-1 samples resolved into mres.
    glBindFramebuffer(GL_FRAMEBUFFER, fb_s);
    glViewport(0, 0, kT, kT);
    glClearColor(0.05f, 0.02f * static_cast<float>(f % 40), 0.3f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    glUseProgram(fill);
    glUniform1f(fill_k, 0.02f * static_cast<float>(f % 45));
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb_m);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb_r);
    glBlitFramebuffer(0, 0, kT, kT, 0, 0, kT, kT, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb_a);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb_ar);
    for (int layer = 0; layer < 2; ++layer) {  // each layer resolved into one half of mares
      glFramebufferTextureLayer(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, msa, 0, layer);
      glBlitFramebuffer(0, 0, kT, kT, layer * kT, 0, (layer + 1) * kT, kT, GL_COLOR_BUFFER_BIT,
                        GL_NEAREST);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
    glClearColor(0.2f, 0.1f, 0.02f * static_cast<float>(f % 30), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(show);
    glUniform2f(show_shift, 0.03f * static_cast<float>(f % 33), 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_1D, tex1d);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D_ARRAY, tex1da);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, scol);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, mres);
    glActiveTexture(GL_TEXTURE4);
    glBindTexture(GL_TEXTURE_2D, mares);
    glActiveTexture(GL_TEXTURE0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// Textures copied from framebuffers and 1/4/16-bit stencil renderbuffers drawn once
// (issue 9).
struct CopyTargets {
  static constexpr int kT = 32;
  GLuint copied = 0, part = 0, drawn = 0, copy = 0, dxt1 = 0, fill = 0, show = 0, vao = 0;
  GLuint sfb[3] = {0, 0, 0}, scol[3] = {0, 0, 0};
  GLint fill_k = -1, show_shift = -1;
  void setup() {
    const char* vs =
        "#version 430\n"
        "out vec2 uv;\n"
        "void main() { vec2 p = vec2(gl_VertexID & 1, gl_VertexID >> 1);\n"
        "  uv = p; gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }\n";
    const char* fill_fs =
        "#version 430\n"
        "in vec2 uv; out vec4 o; uniform float k;\n"
        "void main() { o = vec4(uv.x, k, 1.0 - uv.y * k, 1.0); }\n";
    const char* show_fs =
        "#version 430\n"
        "in vec2 uv; out vec4 o; uniform vec2 shift; layout(binding = 0) uniform sampler2D t[8];\n"
        "void main() { vec2 q = fract(uv + shift); ivec2 p = ivec2(q * 32.0);\n"
        "  int band = int(q.y * 8.0);\n"
        "  o = band == 0 ? texelFetch(t[0], p, 0) : band == 1 ? texelFetch(t[1], p, 0)\n"
        "    : band == 2 ? texelFetch(t[2], p, 0) : band == 3 ? texelFetch(t[3], p, 0)\n"
        "    : band == 4 ? texelFetch(t[4], p, 0) : band == 5 ? texelFetch(t[5], p, 0)\n"
        "    : band == 6 ? texelFetch(t[6], p, 0) : texelFetch(t[7], p, 0); }\n";
    const char* blocks_fs =  // any 64 bits are a DXT1 block: colours from the position
        "#version 430\n"
        "out uvec2 o;\n"
        "void main() { uvec2 p = uvec2(gl_FragCoord.xy);\n"
        "  o = uvec2((p.x * 0x3A1Fu) ^ (p.y * 0x0451u << 16), 0x1B6C93E4u * (p.x + 3u * p.y + "
        "1u)); }\n";
    fill = program(vs, fill_fs);
    fill_k = glGetUniformLocation(fill, "k");
    show = program(vs, show_fs);
    show_shift = glGetUniformLocation(show, "shift");
    const GLint units[] = {0, 1, 2, 3, 4, 5, 6, 7};
    glProgramUniform1iv(show, glGetUniformLocation(show, "t"), 8, units);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    GLuint t[7];
    glGenTextures(7, t);
    copied = t[0];
    part = t[1];
    drawn = t[2];
    copy = t[3];
    // A picture on the window, copied into a new texture and into part of an uploaded one.
    glUseProgram(fill);
    glUniform1f(fill_k, 0.7f);
    glClearColor(0.3f, 0.2f, 0.9f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindTexture(GL_TEXTURE_2D, copied);
    glCopyTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 8, 4, kT, kT, 0);
    std::vector<GLubyte> grey(kT * kT * 4, 90);
    glBindTexture(GL_TEXTURE_2D, part);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kT, kT, 0, GL_RGBA, GL_UNSIGNED_BYTE, grey.data());
    glCopyTexSubImage2D(GL_TEXTURE_2D, 0, 4, 8, 20, 16, 20, 12);
    glBindTexture(GL_TEXTURE_2D, 0);  // and into the default texture (no texture bound)
    glCopyTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 24, 20, kT, kT, 0);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    // A framebuffer texture drawn into, copied into one never attached.
    glBindTexture(GL_TEXTURE_2D, drawn);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, kT, kT);
    glBindTexture(GL_TEXTURE_2D, copy);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, kT, kT);
    GLuint fb = 0;
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, drawn, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      die("the copy source framebuffer is not complete");
    glViewport(0, 0, kT, kT);
    glClearColor(0.8f, 0.5f, 0.1f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUniform1f(fill_k, 0.3f);
    glDrawArrays(GL_TRIANGLES, 1, 3);
    glCopyImageSubData(drawn, GL_TEXTURE_2D, 0, 0, 0, 0, copy, GL_TEXTURE_2D, 0, 0, 0, 0, kT, kT,
                       1);
    // DXT1 blocks drawn as RG32UI texels (GPU compression's last step), copied in.
    GLuint blocks = 0, bfb = 0;
    glGenTextures(1, &blocks);
    glBindTexture(GL_TEXTURE_2D, blocks);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RG32UI, kT / 4, kT / 4);
    glGenTextures(1, &dxt1);
    glBindTexture(GL_TEXTURE_2D, dxt1);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_COMPRESSED_RGB_S3TC_DXT1_EXT, kT, kT);
    glGenFramebuffers(1, &bfb);
    glBindFramebuffer(GL_FRAMEBUFFER, bfb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, blocks, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      die("the block framebuffer is not complete");
    glViewport(0, 0, kT / 4, kT / 4);
    glUseProgram(program(vs, blocks_fs));
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glCopyImageSubData(blocks, GL_TEXTURE_2D, 0, 0, 0, 0, dxt1, GL_TEXTURE_2D, 0, 0, 0, 0, kT / 4,
                       kT / 4, 1);
    glUseProgram(fill);
    glViewport(0, 0, kT, kT);
    // Stencil renderbuffers of 1, 4 and 16 bits: 0 cleared, 1 where a triangle was drawn.
    const GLenum formats[] = {GL_STENCIL_INDEX1, GL_STENCIL_INDEX4, GL_STENCIL_INDEX16};
    GLuint rb[3];
    glGenRenderbuffers(3, rb);
    glGenFramebuffers(3, sfb);
    glEnable(GL_STENCIL_TEST);
    glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
    glStencilFunc(GL_ALWAYS, 1, 1);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glClearStencil(0);
    for (int i = 0; i < 3; ++i) {
      scol[i] = t[4 + i];
      glBindTexture(GL_TEXTURE_2D, scol[i]);
      glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, kT, kT);
      glBindRenderbuffer(GL_RENDERBUFFER, rb[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[i], kT, kT);
      glBindFramebuffer(GL_FRAMEBUFFER, sfb[i]);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, scol[i], 0);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rb[i]);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        die("a stencil-index framebuffer is not complete");
      glClear(GL_STENCIL_BUFFER_BIT);
      glDrawArrays(GL_TRIANGLES, i % 2, 3);
    }
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glStencilFunc(GL_EQUAL, 1, 1);
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
  }
  void frame(int f) {
    glUseProgram(fill);
    glViewport(0, 0, kT, kT);
    glEnable(GL_STENCIL_TEST);
    for (int i = 0; i < 3; ++i) {  // through each frame-0 stencil
      glBindFramebuffer(GL_FRAMEBUFFER, sfb[i]);
      glClearColor(0.1f * static_cast<float>(i), 0.02f * static_cast<float>(f % 40), 0.3f, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glUniform1f(fill_k, 0.02f * static_cast<float>((f + 9 * i) % 45));
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
    glClearColor(0.2f, 0.1f, 0.02f * static_cast<float>(f % 30), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(show);
    glUniform2f(show_shift, 0.03f * static_cast<float>(f % 33), 0);
    const GLuint shown[] = {copied, part, copy, scol[0], scol[1], scol[2], dxt1, 0};
    for (int i = 0; i < 8; ++i) {
      glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
      glBindTexture(GL_TEXTURE_2D, shown[i]);
    }
    glActiveTexture(GL_TEXTURE0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: journal_gaps orphan-buffer|list-scopes|share-group|int-targets|more-targets|"
        "copy-targets [FRAMES]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "journal_gaps: FRAMES must be a positive number, not '%s'\n", argv[2]);
    return 2;
  }
  if (mode != "orphan-buffer" && mode != "list-scopes" && mode != "share-group" &&
      mode != "int-targets" && mode != "more-targets" && mode != "copy-targets") {
    std::fprintf(stderr,
                 "journal_gaps: unknown mode '%s'; modes: orphan-buffer list-scopes share-group "
                 "int-targets more-targets copy-targets\n",
                 mode.c_str());
    return 2;
  }
  openWindow();
  OrphanBuffer ob;
  ListScopes ls;
  ShareGroup sg;
  IntTargets it;
  MoreTargets mt;
  CopyTargets ct;
  if (mode == "orphan-buffer")
    ob.setup();
  else if (mode == "list-scopes")
    ls.setup();
  else if (mode == "share-group")
    sg.setup();
  else if (mode == "int-targets")
    it.setup();
  else if (mode == "more-targets")
    mt.setup();
  else
    ct.setup();
  for (int f = 0; f < frames; ++f) {
    if (mode == "orphan-buffer")
      ob.frame(f);
    else if (mode == "list-scopes")
      ls.frame(f);
    else if (mode == "share-group")
      sg.frame(f);
    else if (mode == "int-targets")
      it.frame(f);
    else if (mode == "more-targets")
      mt.frame(f);
    else
      ct.frame(f);
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "journal_gaps: GL error 0x%04X in frame %d of %s\n", e, f, mode.c_str());
      return 1;
    }
    glXSwapBuffers(g_dpy, g_win);
  }
  glXMakeCurrent(g_dpy, None, nullptr);
  glXDestroyContext(g_dpy, g_ctx);
  XDestroyWindow(g_dpy, g_win);
  XCloseDisplay(g_dpy);
  return 0;
}
