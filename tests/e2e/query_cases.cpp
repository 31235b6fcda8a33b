// query_cases: queries in display lists, per-eye occlusion queries and transform feedback
// objects, for tests/e2e/query_cases.sh and query_stereo.sh (issue 3).
//
//   query_cases MODE [FRAMES]   MODE:
//   dlist       the scene of cond_render's same-frame mode (a grey occluder that slides off the
//               hidden box in frames where f % 10 >= 5, a GL_SAMPLES_PASSED query on a hidden
//               and on a visible box, a red and a green square inside glBeginConditionalRender
//               on them), but the query brackets and the conditional renders are display
//               lists called every frame: the queries' list compiled with GL_COMPILE before
//               frame 0 (with glGenQueries inside the glNewList: executed at once, not
//               compiled), the conditional renders' list with GL_COMPILE_AND_EXECUTE in frame 0.
//               The program checks what GL compiled: the query names exist right after the
//               glNewList, and no query ran while compiling with GL_COMPILE.
//   dlist-reuse the same, with two queries generated before the lists' and deleted after
//               them, and in frame 3 the lists' queries deleted and their names generated
//               again (with Mesa's driconf force_gl_names_reuse, set by the program): the lists
//               then run new queries under the names they were compiled with. A blue square
//               is drawn inside a conditional render on the hidden box's query outside the
//               lists, every frame.
//   stereo      a scene for one front wall at z = -1.5 m with the head at (0, 1.5, 0) and the
//               eyes 0.2 m apart: an occluder at z = -1 covering x < 0 hides a small box at
//               (0, 1.5, -3) from the left eye but not from the right one; a red square
//               around the box is drawn inside glBeginConditionalRender on the box's query
//               (same frame), so it shows for the right eye only. Eye space is tracker space
//               (camera at the origin, glFrustum), as in tests/apps/cave_lines.
//   stereo-prev the same, but each frame's conditional render uses the query of the frame
//               before (two queries, ping-pong); frame 0 draws no square.
//   tf-every    transform feedback objects: three generated one by one, the first two deleted
//               (so a late joiner's names differ from the master's); the third gets a buffer
//               at index 0 (glBindBufferBase while it is bound), the default object another.
//               Every frame captures two animated triangles into the third object (rasterizer
//               discard) and draws them with glDrawTransformFeedback.
//   tf-once     the same, but the triangles are captured once, before frame 0; every frame
//               only draws them with glDrawTransformFeedback (moved by a uniform).
//   tf-separate tf-once with GL_SEPARATE_ATTRIBS: position into the object's buffer at index
//               0, colour into another at index 1.
//   tf-skip     tf-once with the varyings pos, gl_SkipComponents2, gl_NextBuffer, dcol (the
//               colour's red and green as a dvec2), gl_SkipComponents2: 24 bytes a vertex at
//               index 0 and at index 1, the colour drawn from doubles (glVertexAttribLPointer).
//   tf-paused   tf-every, but each frame's capture is begun (and paused, and the object
//               unbound) at the end of the frame before, and resumed, drawn into and ended in
//               its frame: a capture is paused at every frame end.
//   tf-running  the same without the pause: a capture is running over every swap.
//
// 64x64 GLX window, compatibility context. Exit 0 after FRAMES swaps, 2 on a bad argument, 1
// when glGetError reports an error or a query result is not what the scene makes it.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../apps/gl_shader.h"
#include "../apps/glx_window.h"

namespace {

constexpr int kSize = 64;

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "query_cases: %s\n", what.c_str());
  std::exit(1);
}

void checkError(const char* where, int f) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "GL error 0x%04X %s in frame %d", e, where, f);
    die(buf);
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

bool occluded(int f) {
  return f % 10 < 5;
}

void identity() {
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
}

// ---------------------------------------------------------------- dlist

int runDlist(const glx_window::Opened& w, int frames, bool reuse) {
  identity();
  glDepthFunc(GL_LESS);
  // The queries' list: glGenQueries inside glNewList runs at once (GL 4.2 compatibility
  // profile 5.5.1, "Commands Not Usable In Display Lists"); glBeginQuery/glEndQuery are compiled.
  const GLuint lists = glGenLists(2);
  const GLuint query_list = lists, cond_list = lists + 1;
  GLuint q[2] = {0, 0};
  GLuint extra[2] = {0, 0};  // dlist-reuse: names before the lists' (deleted after)
  if (reuse) glGenQueries(2, extra);
  glNewList(query_list, GL_COMPILE);
  glGenQueries(2, q);
  glBeginQuery(GL_SAMPLES_PASSED, q[0]);
  quad(-0.8f, -0.4f, -0.2f, 0.4f, 0.5f);  // the hidden box, behind the occluder
  glEndQuery(GL_SAMPLES_PASSED);
  glBeginQuery(GL_SAMPLES_PASSED, q[1]);
  quad(0.2f, -0.4f, 0.8f, 0.4f, 0.5f);  // the visible box
  glEndQuery(GL_SAMPLES_PASSED);
  glEndList();
  checkError("compiling the queries' list", -1);
  if (!q[0] || !q[1] || q[0] == q[1]) die("glGenQueries inside glNewList made no queries");
  if (reuse) glDeleteQueries(2, extra);
  // Compiled, not run: the queries have never been begun, so asking for a result is an error.
  GLuint avail = 0;
  glGetQueryObjectuiv(q[0], GL_QUERY_RESULT_AVAILABLE, &avail);
  if (glGetError() != GL_INVALID_OPERATION) die("a query compiled into a GL_COMPILE list has run");
  for (int f = 0; f < frames; ++f) {
    if (reuse && f == 3) {
      // The lists' queries deleted; four generated one by one (GL hands out the lowest free
      // names: the extra ones', then the lists'), the first two deleted: the lists' names are
      // new queries now, which the lists run and the conditional renders use.
      glDeleteQueries(2, q);
      GLuint t[4];
      for (GLuint& n : t) glGenQueries(1, &n);
      glDeleteQueries(1, &t[0]);
      glDeleteQueries(1, &t[1]);
      if (t[2] != q[0] || t[3] != q[1])
        die("GL did not give the deleted queries' names again (force_gl_names_reuse)");
    }
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    const float dy = occluded(f) ? 0.0f : -1.2f;
    glColor3f(0.5f, 0.5f, 0.5f);
    quad(-0.9f, -0.6f + dy, -0.1f, 0.6f + dy, -0.2f);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    glCallList(query_list);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    if (f == 0) {
      glNewList(cond_list, GL_COMPILE_AND_EXECUTE);
      glBeginConditionalRender(q[0], GL_QUERY_WAIT);
      glColor3f(1.0f, 0.0f, 0.0f);
      quad(-0.7f, -0.3f, -0.3f, 0.3f, 0.0f);
      glEndConditionalRender();
      glBeginConditionalRender(q[1], GL_QUERY_WAIT);
      glColor3f(0.0f, 1.0f, 0.0f);
      quad(0.3f, -0.3f, 0.7f, 0.3f, 0.0f);
      glEndConditionalRender();
      glEndList();
    } else {
      glCallList(cond_list);
    }
    if (reuse) {  // a conditional render outside the lists, on the hidden box's query
      glBeginConditionalRender(q[0], GL_QUERY_WAIT);
      glColor3f(0.0f, 0.0f, 1.0f);
      quad(-0.7f, -0.9f, -0.3f, -0.5f, 0.0f);
      glEndConditionalRender();
    }
    GLuint hidden = 0, visible = 0;
    glGetQueryObjectuiv(q[0], GL_QUERY_RESULT, &hidden);
    glGetQueryObjectuiv(q[1], GL_QUERY_RESULT, &visible);
    if ((hidden == 0) != occluded(f) || visible == 0) {
      std::fprintf(stderr, "query_cases: frame %d: hidden box %u samples, visible box %u\n", f,
                   hidden, visible);
      return 1;
    }
    checkError("in dlist", f);
    glXSwapBuffers(w.dpy, w.win);
  }
  return 0;
}

// ---------------------------------------------------------------- stereo

int runStereo(const glx_window::Opened& w, int frames, bool prev) {
  glViewport(0, 0, kSize, kSize);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-0.1, 0.1, -0.1, 0.1, 0.1, 100.0);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDepthFunc(GL_LESS);
  GLuint q[2];
  glGenQueries(2, q);
  for (int f = 0; f < frames; ++f) {
    const int set = prev ? f % 2 : 0;
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    // The occluder: x < 0 at z = -1 (the left eye's rays to the box cross it at x in
    // [-0.083, -0.05], the right eye's at [0.05, 0.083]).
    glColor3f(0.5f, 0.5f, 0.5f);
    quad(-2.0f, 1.0f, 0.0f, 2.0f, -1.0f);
    // A blue frame beyond the box, so the eyes' images differ everywhere the wall shows.
    glColor3f(0.2f, 0.3f, 0.9f);
    quad(-1.0f, 0.6f, 1.0f, 0.7f, -3.5f);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    glBeginQuery(GL_SAMPLES_PASSED, q[set]);
    quad(-0.05f, 1.45f, 0.05f, 1.55f, -3.0f);
    glEndQuery(GL_SAMPLES_PASSED);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    if (!prev || f > 0) {
      glBeginConditionalRender(q[prev ? 1 - set : 0], GL_QUERY_WAIT);
      glColor3f(1.0f, 0.0f, 0.0f);
      quad(-0.4f, 1.1f, 0.4f, 1.9f, -3.0f);
      glEndConditionalRender();
    }
    checkError("in stereo", f);
    glXSwapBuffers(w.dpy, w.win);
  }
  return 0;
}

// ---------------------------------------------------------------- transform feedback

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("query_cases", type, src);
}

GLuint link(GLuint p) {
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) die("a program does not link");
  return p;
}

enum class Tf { kEvery, kOnce, kSeparate, kSkip, kPaused, kRunning };

int runTf(const glx_window::Opened& w, int frames, Tf mode) {
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (!version || std::atof(version) < 4.1) die("transform feedback modes need GL 4.1");
  const bool every = mode == Tf::kEvery || mode == Tf::kPaused || mode == Tf::kRunning;
  // Capture: two triangles from gl_VertexID, turned by `phase`; position and colour out
  // (tf-skip: the colour's red and green as a dvec2).
  const char* capture_vs =
      "#version 400\n"
      "uniform float phase; out vec4 pos; out vec4 col; out dvec2 dcol;\n"
      "void main() {\n"
      "  int t = gl_VertexID / 3, k = gl_VertexID % 3;\n"
      "  float a = phase + float(t) * 3.14159 + float(k) * 2.0944;\n"
      "  vec2 c = t == 0 ? vec2(-0.45, 0.1) : vec2(0.45, -0.1);\n"
      "  pos = vec4(c + 0.4 * vec2(cos(a), sin(a)), 0.0, 1.0);\n"
      "  col = vec4(k == 0 ? 1.0 : 0.2, k == 1 ? 1.0 : 0.3, k == 2 ? 1.0 : 0.1, 1.0);\n"
      "  dcol = dvec2(col.rg);\n"
      "  gl_Position = pos; }\n";
  const char* draw_vs =
      "#version 400\n"
      "layout(location = 0) in vec4 pos; layout(location = 1) in vec4 col;\n"
      "uniform vec2 shift; out vec4 c;\n"
      "void main() { c = col; gl_Position = vec4(pos.xy + shift, pos.zw); }\n";
  const char* draw_double_vs =
      "#version 410\n"
      "layout(location = 0) in vec4 pos; layout(location = 1) in dvec2 dcol;\n"
      "uniform vec2 shift; out vec4 c;\n"
      "void main() { c = vec4(vec2(dcol), 0.5, 1.0); gl_Position = vec4(pos.xy + shift, pos.zw); "
      "}\n";
  const char* draw_fs =
      "#version 400\n"
      "in vec4 c; out vec4 o; void main() { o = c; }\n";
  GLuint capture = glCreateProgram();
  glAttachShader(capture, shader(GL_VERTEX_SHADER, capture_vs));
  // tf-skip: buffer 0 pos and two skipped floats (24 bytes a vertex), buffer 1 the dvec2
  // colour and two skipped floats (24 bytes).
  const char* varyings[] = {"pos", "col"};
  const char* skipped[] = {"pos", "gl_SkipComponents2", "gl_NextBuffer", "dcol",
                           "gl_SkipComponents2"};
  if (mode == Tf::kSkip)
    glTransformFeedbackVaryings(capture, 5, skipped, GL_INTERLEAVED_ATTRIBS);
  else
    glTransformFeedbackVaryings(
        capture, 2, varyings, mode == Tf::kSeparate ? GL_SEPARATE_ATTRIBS : GL_INTERLEAVED_ATTRIBS);
  link(capture);
  const GLint phase = glGetUniformLocation(capture, "phase");
  GLuint draw = glCreateProgram();
  glAttachShader(draw, shader(GL_VERTEX_SHADER, mode == Tf::kSkip ? draw_double_vs : draw_vs));
  glAttachShader(draw, shader(GL_FRAGMENT_SHADER, draw_fs));
  link(draw);
  const GLint shift = glGetUniformLocation(draw, "shift");
  // Three transform feedback objects, one by one; the first two deleted.
  GLuint tf[3];
  for (GLuint& t : tf) glGenTransformFeedbacks(1, &t);
  glDeleteTransformFeedbacks(2, tf);
  const GLuint obj = tf[2];
  GLuint bufs[3];
  glGenBuffers(3, bufs);
  const GLuint captured = bufs[0], other = bufs[1], second = bufs[2];
  for (GLuint b : bufs) {
    glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, b);
    glBufferData(GL_TRANSFORM_FEEDBACK_BUFFER, 6 * 32, nullptr, GL_DYNAMIC_COPY);
  }
  glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, obj);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, captured);  // the object's binding
  if (mode == Tf::kSeparate || mode == Tf::kSkip)
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 1, second);
  glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, 0);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, other);  // the default object's
  GLuint vao = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, captured);
  if (mode == Tf::kSeparate) {
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 16, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, second);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 16, nullptr);
  } else if (mode == Tf::kSkip) {
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 24, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, second);
    glVertexAttribLPointer(1, 2, GL_DOUBLE, 24, nullptr);
  } else {
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 32, nullptr);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<const void*>(16));
  }
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  // tf-paused / tf-running: each frame's capture is begun at the end of the frame before
  // (paused, or running over the swap) and resumed, drawn into and ended in the next.
  const bool across = mode == Tf::kPaused || mode == Tf::kRunning;
  auto captureInto = [&](float a, bool begun) {
    // (A running capture refuses a program or object change: it has both already.)
    const bool running = begun && mode == Tf::kRunning;
    if (!running) glUseProgram(capture);
    if (!begun) glUniform1f(phase, a);
    glEnable(GL_RASTERIZER_DISCARD);
    if (!running) glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, obj);
    if (!begun)
      glBeginTransformFeedback(GL_TRIANGLES);
    else if (mode == Tf::kPaused)
      glResumeTransformFeedback();
    glDrawArrays(GL_TRIANGLES, 0, 6);
    glEndTransformFeedback();
    glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, 0);
    glDisable(GL_RASTERIZER_DISCARD);
  };
  if (!every) captureInto(0.3f, false);
  for (int f = 0; f < frames; ++f) {
    if (every) captureInto(0.3f + 0.11f * static_cast<float>(f), across && f > 0);
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(draw);
    glUniform2f(shift, 0.02f * static_cast<float>(f % 10), 0.0f);
    glDrawTransformFeedback(GL_TRIANGLES, obj);
    if (across) {  // the next frame's capture, begun now
      glUseProgram(capture);
      glUniform1f(phase, 0.3f + 0.11f * static_cast<float>(f + 1));
      glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, obj);
      glBeginTransformFeedback(GL_TRIANGLES);
      if (mode == Tf::kPaused) {
        glPauseTransformFeedback();
        glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, 0);
        glUseProgram(draw);
      }
    }
    checkError("in a tf mode", f);
    glXSwapBuffers(w.dpy, w.win);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: query_cases dlist|dlist-reuse|stereo|stereo-prev|tf-every|tf-once|tf-separate|"
        "tf-skip|tf-paused|tf-running [FRAMES]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "query_cases: FRAMES must be a positive number, not '%s'\n", argv[2]);
    return 2;
  }
  const char* const modes[] = {"dlist",   "dlist-reuse", "stereo",  "stereo-prev", "tf-every",
                               "tf-once", "tf-separate", "tf-skip", "tf-paused",   "tf-running"};
  if (std::find(std::begin(modes), std::end(modes), mode) == std::end(modes)) {
    std::fprintf(
        stderr,
        "query_cases: unknown mode '%s'; modes: dlist dlist-reuse stereo stereo-prev tf-every "
        "tf-once tf-separate tf-skip tf-paused tf-running\n",
        mode.c_str());
    return 2;
  }
  // dlist-reuse needs a GL that gives deleted names again, as most drivers do; Mesa does
  // when its driconf option force_gl_names_reuse is set (read when the context is made).
  if (mode == "dlist-reuse") setenv("force_gl_names_reuse", "true", 1);
  const glx_window::Opened w = glx_window::open("query_cases", kSize, true, false);
  GLXContext ctx = glx_window::makeCurrent("query_cases", w);
  glViewport(0, 0, kSize, kSize);
  int rc = 0;
  if (mode == "dlist" || mode == "dlist-reuse")
    rc = runDlist(w, frames, mode == "dlist-reuse");
  else if (mode == "stereo" || mode == "stereo-prev")
    rc = runStereo(w, frames, mode == "stereo-prev");
  else
    rc = runTf(w, frames,
               mode == "tf-every"      ? Tf::kEvery
               : mode == "tf-once"     ? Tf::kOnce
               : mode == "tf-separate" ? Tf::kSeparate
               : mode == "tf-skip"     ? Tf::kSkip
               : mode == "tf-paused"   ? Tf::kPaused
                                       : Tf::kRunning);
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
  return rc;
}
