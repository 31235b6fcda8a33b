// cond_render: occlusion queries and conditional rendering, for tests/e2e/cond_render.sh.
//
//   cond_render MODE [FRAMES]   MODE:
//   same-frame  every frame: draws a grey occluder (depth written), runs a GL_SAMPLES_PASSED
//               query on the bounding box of an object behind it and one on the box of an
//               object beside it (colour and depth writes off), then, depth test off, draws
//               a red square inside glBeginConditionalRender(hidden query, GL_QUERY_WAIT) and
//               a green one inside the visible query's. The occluder slides away in frames
//               where f % 10 >= 5, so the hidden query passes there and the red square shows.
//   prev-frame  the same, but each frame's conditional renders use the queries of the frame
//               before (two sets of queries, ping-pong), as programs do to avoid waiting; frame
//               0 draws no conditional squares.
// In frame 12 the visible query is deleted and a new one generated (glDeleteQueries /
// glGenQueries), in frame 20 the hidden one made again by glCreateQueries when GL 4.5 has it.
//
// The program checks its own queries: the hidden one must count 0 samples exactly in the
// occluded frames (else exit 1: the test would prove nothing). 64x64 GLX window,
// compatibility context. Exit 0 after FRAMES swaps, 2 on a bad argument, 1 when glGetError
// reports an error or a query result is not what the scene makes it.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../apps/glx_window.h"

namespace {

constexpr int kSize = 64;

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "cond_render: %s\n", what);
  std::exit(1);
}

void quad(float x0, float y0, float x1, float y1, float z) {
  glBegin(GL_QUADS);
  glVertex3f(x0, y0, z);
  glVertex3f(x1, y0, z);
  glVertex3f(x1, y1, z);
  glVertex3f(x0, y1, z);
  glEnd();
}

bool occluded(int f) {
  return f % 10 < 5;
}

// The hidden object's box: left half, behind the occluder (z = 0.5; the occluder at -0.2).
void hiddenBox() {
  quad(-0.8f, -0.4f, -0.2f, 0.4f, 0.5f);
}
// The visible object's box: right half, nothing in front of it.
void visibleBox() {
  quad(0.2f, -0.4f, 0.8f, 0.4f, 0.5f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: cond_render same-frame|prev-frame [FRAMES]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "cond_render: FRAMES must be a positive number, not '%s'\n", argv[2]);
    return 2;
  }
  if (mode != "same-frame" && mode != "prev-frame") {
    std::fprintf(stderr, "cond_render: unknown mode '%s'; modes: same-frame prev-frame\n",
                 mode.c_str());
    return 2;
  }
  const bool prev = mode == "prev-frame";
  const glx_window::Opened w = glx_window::open("cond_render", kSize, true, false);
  GLXContext ctx = glx_window::makeCurrent("cond_render", w);
  glViewport(0, 0, kSize, kSize);
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const bool dsa = version && std::atof(version) >= 4.5;
  GLint bits = 0;
  glGetQueryiv(GL_SAMPLES_PASSED, GL_QUERY_COUNTER_BITS, &bits);
  if (bits == 0) die("GL_SAMPLES_PASSED queries count no bits");

  // [set][0]: hidden, [set][1]: visible. Same-frame mode uses set 0 only.
  GLuint q[2][2];
  glGenQueries(2, q[0]);
  glGenQueries(2, q[1]);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDepthFunc(GL_LESS);

  for (int f = 0; f < frames; ++f) {
    const int set = prev ? f % 2 : 0;
    if (f == 12) {  // a query deleted and generated again
      glDeleteQueries(1, &q[set][1]);
      glGenQueries(1, &q[set][1]);
    }
    if (f == 20 && dsa) {  // ... and one made by glCreateQueries
      glDeleteQueries(1, &q[set][0]);
      glCreateQueries(GL_SAMPLES_PASSED, 1, &q[set][0]);
    }
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    // The occluder: covers the hidden box, or slides off to the bottom.
    const float dy = occluded(f) ? 0.0f : -1.2f;
    glColor3f(0.5f, 0.5f, 0.5f);
    quad(-0.9f, -0.6f + dy, -0.1f, 0.6f + dy, -0.2f);
    // The queries, on the boxes, writing nothing.
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    glBeginQuery(GL_SAMPLES_PASSED, q[set][0]);
    hiddenBox();
    glEndQuery(GL_SAMPLES_PASSED);
    glBeginQuery(GL_SAMPLES_PASSED, q[set][1]);
    visibleBox();
    glEndQuery(GL_SAMPLES_PASSED);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    // Conditional draws on top of everything (depth test off), as a flare or a label is: only
    // the query decides whether they show.
    glDisable(GL_DEPTH_TEST);
    const int use = prev ? 1 - set : 0;
    if (!prev || f > 0) {
      glBeginConditionalRender(q[use][0], GL_QUERY_WAIT);
      glColor3f(1.0f, 0.0f, 0.0f);
      quad(-0.7f, -0.3f, -0.3f, 0.3f, 0.0f);
      glEndConditionalRender();
      glBeginConditionalRender(q[use][1], GL_QUERY_WAIT);
      glColor3f(0.0f, 1.0f, 0.0f);
      quad(0.3f, -0.3f, 0.7f, 0.3f, 0.0f);
      glEndConditionalRender();
    }
    // The master's own results must be what the scene makes them.
    GLuint hidden = 0, visible = 0;
    glGetQueryObjectuiv(q[set][0], GL_QUERY_RESULT, &hidden);
    glGetQueryObjectuiv(q[set][1], GL_QUERY_RESULT, &visible);
    if ((hidden == 0) != occluded(f) || visible == 0) {
      std::fprintf(stderr, "cond_render: frame %d: hidden box %u samples, visible box %u\n", f,
                   hidden, visible);
      return 1;
    }
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "cond_render: GL error 0x%04X in frame %d of %s\n", e, f, mode.c_str());
      return 1;
    }
    glXSwapBuffers(w.dpy, w.win);
  }
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
  return 0;
}
