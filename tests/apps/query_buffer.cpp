// query_buffer: query results written into a GL_QUERY_BUFFER and used on the GPU, for
// tests/e2e/query_buffer.sh (docs/gl-stream.md, "Queries and conditional rendering").
//
//   query_buffer [FRAMES] [print | view L R B T N F EX EY EZ]
//
// Every frame draws a grey occluder that covers more of a box each frame (none of it in
// frames where f % 8 == 0, all of it where f % 8 == 7), runs GL_SAMPLES_PASSED queries on
// that box and on a box beside it and a GL_ANY_SAMPLES_PASSED query on the first (colour and
// depth writes off), and writes their results into a buffer bound at GL_QUERY_BUFFER:
// glGetQueryObjectuiv (hidden, visible), glGetQueryObjectui64v (hidden, 64 bits),
// glGetQueryBufferObjectuiv (visible, GL 4.5), and the any-samples result as the instance
// count of a glDrawArraysIndirect command in the same buffer. The buffer is then read on the
// GPU: bound as a uniform block, a shader paints four strips of the window's top half in
// colours that encode the counts (red = bits 0-7, green = 8-15, blue = 16-23), and the
// indirect draw paints a red square in the bottom half only where the box was not all
// covered. The buffer starts as 0xAB bytes (the instance count as 0), so a result never
// written shows.
// The program checks on the master that the buffer holds what glGetQueryObjectuiv into its
// own memory returns, and that the counts follow the occluder (else exit 1: the test would
// prove nothing).
// `print`: no checks of the counts; every frame prints what glGetQueryObjectuiv into the
// program's memory returns ("frame F: hidden H visible V any A"), for tests/e2e/
// cheap_query.sh (a cheap master runs no draws, so its results are not the scene's).
// `view ...`: the boxes and the occluder through a perspective: projection glFrustum(L, R, B,
// T, N, F) then glTranslated(-EX, -EY, -EZ), the scene in eye space at z = -2.8 (occluder)
// and -3.5 (boxes) around y = 1.5, so a CAVE wall replaces the projection with its own and
// its counts differ from the master's (tests/e2e/query_wall.sh); the strips and the square
// are drawn by shaders in window space (no matrix), so they show the counts the same on any
// view. The counts are not checked against the occluder's motion (parallax), only against
// the buffer. 64x64 GLX window, compatibility context. Exit 0 after FRAMES swaps, 2 on a
// bad argument, 3 when GL has no query buffers (GL 4.4), 1 on a GL error.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gl_shader.h"
#include "glx_window.h"

namespace {

constexpr int kSize = 64;
constexpr GLintptr kIndirect = 32;  // the DrawArraysIndirectCommand's offset in the buffer

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "query_buffer: %s\n", what);
  std::exit(1);
}

void check(const char* where, int f) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    std::fprintf(stderr, "query_buffer: GL error 0x%04X %s in frame %d\n", e, where, f);
    std::exit(1);
  }
}

void quad(float x0, float y0, float x1, float y1, float z) {
  glBegin(GL_QUADS);
  glVertex3f(x0, y0, z);
  glVertex3f(x1, y0, z);
  glVertex3f(x1, y1, z);
  glVertex3f(x0, y1, z);
  glEnd();
}

const char* kVs =
    "#version 150 compatibility\n"
    "void main() { gl_Position = gl_Vertex; }\n";
const char* kFs =
    "#version 150 compatibility\n"
    "layout(std140) uniform Results { uvec4 a; uvec4 b; };\n"
    "vec4 code(uint v) {\n"
    "  return vec4(float(v & 255u), float((v >> 8) & 255u), float((v >> 16) & 255u), 255.0) /\n"
    "         255.0;\n"
    "}\n"
    "void main() {\n"
    "  int strip = int(gl_FragCoord.x) / 16;\n"
    "  uint v = strip == 0 ? a.x : strip == 1 ? a.y : strip == 2 ? a.z : b.x;\n"
    "  gl_FragColor = code(v);\n"
    "}\n";

const char* kRedFs =
    "#version 150 compatibility\n"
    "void main() { gl_FragColor = vec4(1.0, 0.0, 0.0, 1.0); }\n";

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("query_buffer", type, src);
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "query_buffer: FRAMES must be a positive number, not '%s'\n", argv[1]);
    return 2;
  }
  const std::string mode = argc > 2 ? argv[2] : "";
  const bool print = mode == "print", view = mode == "view";
  double v[9] = {};
  if (view) {
    if (argc != 12) {
      std::fprintf(stderr, "query_buffer: view takes L R B T N F EX EY EZ\n");
      return 2;
    }
    for (int i = 0; i < 9; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(argv[3 + i], &end);
      if (end == argv[3 + i] || *end) {
        std::fprintf(stderr, "query_buffer: view: '%s' is not a number\n", argv[3 + i]);
        return 2;
      }
    }
  } else if (!mode.empty() && (!print || argc != 3)) {
    std::fprintf(stderr, "query_buffer: unknown mode '%s' (print or view ...)\n", mode.c_str());
    return 2;
  }
  const glx_window::Opened w = glx_window::open("query_buffer", kSize, true, false);
  GLXContext ctx = glx_window::makeCurrent("query_buffer", w);
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (!version || std::atof(version) < 4.4) {
    std::fprintf(stderr, "query_buffer: GL %s has no query buffers\n", version ? version : "?");
    return 3;
  }
  const bool dsa = std::atof(version) >= 4.5;
  glViewport(0, 0, kSize, kSize);

  GLuint q[3];  // hidden (samples), visible (samples), hidden (any samples)
  glGenQueries(3, q);
  // The results' buffer: 0xAB everywhere but the indirect command (4 vertices, no instance
  // until the any-samples query writes its count, first vertex and base instance 0).
  std::vector<uint8_t> init(64, 0xAB);
  const GLuint command[4] = {4, 0, 0, 0};
  std::memcpy(init.data() + kIndirect, command, sizeof command);
  GLuint buf = 0, vbo = 0;
  glGenBuffers(1, &buf);
  glBindBuffer(GL_QUERY_BUFFER, buf);
  glBufferData(GL_QUERY_BUFFER, static_cast<GLsizeiptr>(init.size()), init.data(), GL_DYNAMIC_DRAW);
  glBindBuffer(GL_QUERY_BUFFER, 0);
  // The indirect draw's square (bottom left), from a buffer.
  const float square[] = {-0.8f, -0.8f, -0.3f, -0.8f, -0.3f, -0.3f, -0.8f, -0.3f};
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof square, square, GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);

  GLuint prog = glCreateProgram();
  glAttachShader(prog, shader(GL_VERTEX_SHADER, kVs));
  glAttachShader(prog, shader(GL_FRAGMENT_SHADER, kFs));
  glLinkProgram(prog);
  GLint linked = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &linked);
  if (!linked) die("the program does not link");
  glUniformBlockBinding(prog, glGetUniformBlockIndex(prog, "Results"), 0);
  GLuint red = glCreateProgram();  // view: the square in window space
  glAttachShader(red, shader(GL_VERTEX_SHADER, kVs));
  glAttachShader(red, shader(GL_FRAGMENT_SHADER, kRedFs));
  glLinkProgram(red);
  glGetProgramiv(red, GL_LINK_STATUS, &linked);
  if (!linked) die("the square's program does not link");
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  if (view) {
    glFrustum(v[0], v[1], v[2], v[3], v[4], v[5]);
    glTranslated(-v[6], -v[7], -v[8]);
  }
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  if (view) {  // the quads' z -0.2 (occluder) and 0.5 (boxes) to eye z -2.8 and -3.5
    glTranslatef(0.0f, 1.5f, -3.0f);
    glScalef(1.5f, 1.5f, -1.0f);
  }
  glDepthFunc(GL_LESS);
  check("setting up", 0);

  GLuint last_hidden = 0;
  for (int f = 0; f < frames; ++f) {
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    // The occluder: from the left edge over more of the box (x -0.8 .. -0.2) each frame.
    const float edge = -0.8f + 0.6f * static_cast<float>(f % 8) / 7.0f;
    glColor3f(0.5f, 0.5f, 0.5f);
    if (f % 8 != 0) quad(-1.0f, -1.0f, edge + (f % 8 == 7 ? 0.1f : 0.0f), 1.0f, -0.2f);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    glBeginQuery(GL_SAMPLES_PASSED, q[0]);
    quad(-0.8f, -0.4f, -0.2f, 0.4f, 0.5f);
    glEndQuery(GL_SAMPLES_PASSED);
    glBeginQuery(GL_SAMPLES_PASSED, q[1]);
    quad(0.2f, -0.4f, 0.8f, 0.4f - 0.05f * static_cast<float>(f % 5), 0.5f);
    glEndQuery(GL_SAMPLES_PASSED);
    glBeginQuery(GL_ANY_SAMPLES_PASSED, q[2]);
    quad(-0.8f, -0.4f, -0.2f, 0.4f, 0.5f);
    glEndQuery(GL_ANY_SAMPLES_PASSED);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);

    // The results into the query buffer (offsets into it, not the program's memory).
    glBindBuffer(GL_QUERY_BUFFER, buf);
    glGetQueryObjectuiv(q[0], GL_QUERY_RESULT, reinterpret_cast<GLuint*>(0));
    glGetQueryObjectuiv(q[1], GL_QUERY_RESULT, reinterpret_cast<GLuint*>(4));
    glGetQueryObjectui64v(q[0], GL_QUERY_RESULT, reinterpret_cast<GLuint64*>(8));
    if (dsa) glGetQueryBufferObjectuiv(q[1], buf, GL_QUERY_RESULT, 16);
    glGetQueryObjectuiv(q[2], GL_QUERY_RESULT, reinterpret_cast<GLuint*>(kIndirect + 4));
    glBindBuffer(GL_QUERY_BUFFER, 0);
    check("writing the results", f);
    glMemoryBarrier(GL_UNIFORM_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);

    // The strips: the counts as colours, read by a shader from the buffer.
    glUseProgram(prog);
    glBindBufferRange(GL_UNIFORM_BUFFER, 0, buf, 0, 32);
    quad(-1.0f, 0.5f, 1.0f, 1.0f, 0.0f);
    glUseProgram(0);
    // The square, drawn as often as the any-samples query says.
    glColor3f(1.0f, 0.0f, 0.0f);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glVertexPointer(2, GL_FLOAT, 0, nullptr);
    glEnableClientState(GL_VERTEX_ARRAY);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, buf);
    if (view) glUseProgram(red);
    glDrawArraysIndirect(GL_TRIANGLE_FAN, reinterpret_cast<const void*>(kIndirect));
    if (view) glUseProgram(0);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glDisableClientState(GL_VERTEX_ARRAY);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    check("drawing", f);

    // The master's own results, and what its buffer holds.
    GLuint hidden = 0, visible = 0, any = 0;
    glGetQueryObjectuiv(q[0], GL_QUERY_RESULT, &hidden);
    glGetQueryObjectuiv(q[1], GL_QUERY_RESULT, &visible);
    glGetQueryObjectuiv(q[2], GL_QUERY_RESULT, &any);
    GLuint got[12] = {};
    glBindBuffer(GL_COPY_READ_BUFFER, buf);
    glGetBufferSubData(GL_COPY_READ_BUFFER, 0, sizeof got, got);
    glBindBuffer(GL_COPY_READ_BUFFER, 0);
    if (print) {
      std::printf("frame %d: hidden %u visible %u any %u\n", f, hidden, visible, any);
      std::fflush(stdout);
      check("reading back", f);
      glXSwapBuffers(w.dpy, w.win);
      continue;
    }
    const bool want_dsa = !dsa || got[4] == visible;
    if (got[0] != hidden || got[1] != visible || got[2] != hidden || got[3] != 0 || !want_dsa ||
        got[9] != any) {
      std::fprintf(stderr,
                   "query_buffer: frame %d: the buffer holds %u %u %u:%u %u, any %u; the queries "
                   "say %u %u, any %u\n",
                   f, got[0], got[1], got[2], got[3], got[4], got[9], hidden, visible, any);
      return 1;
    }
    if (view) {
      if (f == 0) std::printf("view: hidden %u visible %u any %u\n", hidden, visible, any);
    } else if ((f % 8 == 7) != (hidden == 0) || visible == 0 || (any != 0) != (hidden != 0) ||
               (f % 8 > 1 && f % 8 < 7 && hidden >= last_hidden)) {
      std::fprintf(stderr,
                   "query_buffer: frame %d: hidden box %u samples (before %u), visible %u\n", f,
                   hidden, last_hidden, visible);
      return 1;
    }
    last_hidden = hidden;
    check("reading back", f);
    glXSwapBuffers(w.dpy, w.win);
  }
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
  return 0;
}
