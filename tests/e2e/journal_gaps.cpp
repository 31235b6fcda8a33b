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
//                  translates and another pops around the drawing.
//   share-group    a texture, a buffer and a display list made in context 1; context 2,
//                  sharing its objects, is made and current, context 1 is destroyed, and
//                  context 2 draws with them every frame (issue 9 gap b).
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
  g_dpy = XOpenDisplay(nullptr);
  if (!g_dpy) die("cannot open the X display");
  int attrs[] = {GLX_RENDER_TYPE,
                 GLX_RGBA_BIT,
                 GLX_DRAWABLE_TYPE,
                 GLX_WINDOW_BIT,
                 GLX_DOUBLEBUFFER,
                 True,
                 GLX_RED_SIZE,
                 8,
                 GLX_GREEN_SIZE,
                 8,
                 GLX_BLUE_SIZE,
                 8,
                 GLX_ALPHA_SIZE,
                 8,
                 GLX_DEPTH_SIZE,
                 24,
                 None};
  int n = 0;
  GLXFBConfig* cfgs = glXChooseFBConfig(g_dpy, DefaultScreen(g_dpy), attrs, &n);
  if (!cfgs || n == 0) die("no RGBA8 double-buffered GLX config");
  XVisualInfo* vi = glXGetVisualFromFBConfig(g_dpy, cfgs[0]);
  XSetWindowAttributes swa{};
  swa.colormap = XCreateColormap(g_dpy, RootWindow(g_dpy, vi->screen), vi->visual, AllocNone);
  g_win = XCreateWindow(g_dpy, RootWindow(g_dpy, vi->screen), 0, 0, kSize, kSize, 0, vi->depth,
                        InputOutput, vi->visual, CWColormap, &swa);
  XMapWindow(g_dpy, g_win);
  g_ctx = glXCreateNewContext(g_dpy, cfgs[0], GLX_RGBA_TYPE, nullptr, True);  // compatibility
  if (!g_ctx) die("cannot create a GL context");
  glXMakeCurrent(g_dpy, g_win, g_ctx);
  g_cfg = cfgs[0];
  XFree(vi);
  XFree(cfgs);
  glViewport(0, 0, kSize, kSize);
}

GLuint shader(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) die("a shader does not compile");
  return s;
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
    prog = glCreateProgram();
    glAttachShader(prog, shader(GL_VERTEX_SHADER, vs));
    glAttachShader(prog, shader(GL_FRAGMENT_SHADER, fs));
    glLinkProgram(prog);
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
  enum : GLuint { kPushScale = 1, kPop, kPushMove, kPopAttrib, kQuad };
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: journal_gaps orphan-buffer|list-scopes|share-group [FRAMES]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "journal_gaps: FRAMES must be a positive number, not '%s'\n", argv[2]);
    return 2;
  }
  if (mode != "orphan-buffer" && mode != "list-scopes" && mode != "share-group") {
    std::fprintf(stderr,
                 "journal_gaps: unknown mode '%s'; modes: orphan-buffer list-scopes share-group\n",
                 mode.c_str());
    return 2;
  }
  openWindow();
  OrphanBuffer ob;
  ListScopes ls;
  ShareGroup sg;
  if (mode == "orphan-buffer")
    ob.setup();
  else if (mode == "list-scopes")
    ls.setup();
  else
    sg.setup();
  for (int f = 0; f < frames; ++f) {
    if (mode == "orphan-buffer")
      ob.frame(f);
    else if (mode == "list-scopes")
      ls.frame(f);
    else
      sg.frame(f);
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
