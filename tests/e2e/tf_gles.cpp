// tf_gles: transform feedback captures in an OpenGL ES 3.0 program, for tests/e2e/query_cases.sh
// (issue 3, docs/gl-stream.md "Transform feedback"): what a capture left in its buffers must
// reach a wall that joins later, though GLES has no glGetBufferSubData (the master reads the
// buffers with glMapBufferRange) and no glDrawTransformFeedback (the program draws the captured
// vertices with glDrawArrays).
//
//   tf_gles once|paused [FRAMES]
//   once    two triangles (position and colour from gl_VertexID, interleaved) captured once,
//           before frame 0, through the default transform feedback object; every frame draws
//           them from the buffer with glDrawArrays, moved by a uniform.
//   paused  a transform feedback object (three generated one by one, the first two deleted,
//           so a late joiner's names differ), GL_SEPARATE_ATTRIBS into two buffers; each
//           frame's capture is begun, paused and the object unbound at the end of the frame
//           before, and resumed, drawn into and ended in its frame, then drawn.
//
// 64x64 EGL window, GLES 3.0 context. Exit 0 after FRAMES swaps, 2 on a bad argument, 1 when
// glGetError reports an error.
#include <GLES3/gl3.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../apps/gles_window.h"

namespace {

constexpr const char* kName = "tf_gles";

GLuint shader(GLenum type, const char* src) {
  return gles_app::shader(kName, type, src);
}

void checkError(int f) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "GL error 0x%04X in frame %d", e, f);
    gles_app::die(kName, buf);
  }
}

GLuint link(GLuint p) {
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) gles_app::die(kName, "a program does not link");
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const bool paused = argc >= 2 && std::strcmp(argv[1], "paused") == 0;
  if (argc < 2 || (!paused && std::strcmp(argv[1], "once") != 0)) {
    std::fprintf(stderr, "usage: tf_gles once|paused [FRAMES]\n");
    return 2;
  }
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "tf_gles: FRAMES must be a positive number, not '%s'\n", argv[2]);
    return 2;
  }
  gles_app::Window window(kName, 3, 0);
  GLuint capture = glCreateProgram();
  glAttachShader(capture,
                 shader(GL_VERTEX_SHADER,
                        "#version 300 es\n"
                        "uniform float phase; out vec4 pos; out vec4 col;\n"
                        "void main() {\n"
                        "  int t = gl_VertexID / 3, k = gl_VertexID % 3;\n"
                        "  float a = phase + float(t) * 3.14159 + float(k) * 2.0944;\n"
                        "  vec2 c = t == 0 ? vec2(-0.45, 0.1) : vec2(0.45, -0.1);\n"
                        "  pos = vec4(c + 0.4 * vec2(cos(a), sin(a)), 0.0, 1.0);\n"
                        "  col = vec4(k == 0 ? 1.0 : 0.2, k == 1 ? 1.0 : 0.3, k == 2 ? 1.0 : 0.1,"
                        " 1.0);\n"
                        "  gl_Position = pos; }\n"));
  // GLES needs a fragment shader in every program, even with rasterizer discard on.
  const char* fs =
      "#version 300 es\n"
      "precision mediump float; in vec4 c; out vec4 o; void main() { o = c; }\n";
  glAttachShader(capture, shader(GL_FRAGMENT_SHADER,
                                 "#version 300 es\n"
                                 "precision mediump float; out vec4 o;\n"
                                 "void main() { o = vec4(1.0); }\n"));
  const char* varyings[] = {"pos", "col"};
  glTransformFeedbackVaryings(capture, 2, varyings,
                              paused ? GL_SEPARATE_ATTRIBS : GL_INTERLEAVED_ATTRIBS);
  link(capture);
  const GLint phase = glGetUniformLocation(capture, "phase");
  GLuint draw = glCreateProgram();
  glAttachShader(draw,
                 shader(GL_VERTEX_SHADER,
                        "#version 300 es\n"
                        "layout(location = 0) in vec4 pos; layout(location = 1) in vec4 col;\n"
                        "uniform vec2 shift; out vec4 c;\n"
                        "void main() { c = col; gl_Position = vec4(pos.xy + shift, pos.zw); }\n"));
  glAttachShader(draw, shader(GL_FRAGMENT_SHADER, fs));
  link(draw);
  const GLint shift = glGetUniformLocation(draw, "shift");
  GLuint obj = 0;
  if (paused) {
    GLuint tf[3];
    for (GLuint& t : tf) glGenTransformFeedbacks(1, &t);
    glDeleteTransformFeedbacks(2, tf);
    obj = tf[2];
  }
  GLuint bufs[2];
  glGenBuffers(2, bufs);
  for (GLuint b : bufs) {
    glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, b);
    glBufferData(GL_TRANSFORM_FEEDBACK_BUFFER, 6 * 32, nullptr, GL_DYNAMIC_COPY);
  }
  glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, obj);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, bufs[0]);
  if (paused) glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 1, bufs[1]);
  glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, 0);
  GLuint vao = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, bufs[0]);
  if (paused) {
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 16, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, bufs[1]);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 16, nullptr);
  } else {
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 32, nullptr);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<const void*>(16));
  }
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  auto begin = [&](float a) {
    glUseProgram(capture);
    glUniform1f(phase, a);
    glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, obj);
    glBeginTransformFeedback(GL_TRIANGLES);
  };
  auto pause = [&] {
    glPauseTransformFeedback();
    glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, 0);
    glUseProgram(draw);
  };
  // (A running capture refuses a program or object change: begin() set both.)
  auto captureAndEnd = [&](bool resume) {
    glEnable(GL_RASTERIZER_DISCARD);
    if (resume) {
      glUseProgram(capture);
      glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, obj);
      glResumeTransformFeedback();
    }
    glDrawArrays(GL_TRIANGLES, 0, 6);
    glEndTransformFeedback();
    glBindTransformFeedback(GL_TRANSFORM_FEEDBACK, 0);
    glDisable(GL_RASTERIZER_DISCARD);
  };
  begin(0.3f);
  if (paused)
    pause();
  else
    captureAndEnd(false);
  for (int f = 0; f < frames; ++f) {
    if (paused) captureAndEnd(true);
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(draw);
    glUniform2f(shift, 0.02f * static_cast<float>(f % 10), 0.0f);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    if (paused) {  // the next frame's capture, begun and paused now
      // (The turn repeats every 24 frames, so a late wall sees the phases a wall streamed
      // from the start sees: at frame 179's, 0.3 + 0.11 * 179, the master's llvmpipe and a
      // wall's drew one pixel 1 apart, whichever frame the wall joined at, 156 or 167.)
      begin(0.3f + 0.11f * static_cast<float>((f + 1) % 24));
      pause();
    }
    checkError(f);
    window.swap();
  }
  return 0;
}
