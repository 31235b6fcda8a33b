// gles31_indirect: an EGL + GLES 3.1 program (X11 window) with indirect draws. Each frame
// glDrawArraysIndirect and glDrawElementsIndirect draw from buffers (vertices, indices and
// commands all rewritten every frame), which the stream carries and the slave replays; then
// one glDrawArraysIndirect over a client-memory vertex array, which OpenGL ES 3.1 forbids: it
// must fail with GL_INVALID_OPERATION and nothing else (the shim reads the commands back
// through a read mapping to find that draw's vertices, and must raise no error of its own
// doing so). glGetError is checked after every frame. Same command line as gl_features:
//   gles31_indirect indirect [FRAMES]
#include <GLES3/gl31.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "gles_window.h"

namespace {

GLuint shader(GLenum type, const char* src) {
  return gles_app::shader("gles31_indirect", type, src);
}

// A fan of 12 triangles around (cx, 0): x, y, r, g, b per vertex, the centre first.
void ring(std::vector<float>& v, float cx, int f) {
  v.insert(v.end(), {cx, 0, 1, 1, 1});
  for (int i = 0; i <= 12; ++i) {
    float a = 6.2831853f * static_cast<float>(i) / 12.0f + 0.07f * static_cast<float>(f);
    v.insert(v.end(), {cx + 0.2f * std::cos(a), 0.2f * std::sin(a), 0.5f + 0.5f * std::sin(a),
                       static_cast<float>(i % 3) / 2.0f, 0.5f});
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "indirect") != 0) {
    std::fprintf(stderr, "usage: gles31_indirect indirect [FRAMES]\n");
    return 2;
  }
  int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) return 2;
  gles_app::Window window("gles31_indirect", 3, 1);
  GLuint prog = glCreateProgram();
  glAttachShader(prog,
                 shader(GL_VERTEX_SHADER,
                        "#version 310 es\n"
                        "layout(location = 0) in vec2 pos;\n"
                        "layout(location = 1) in vec3 color;\n"
                        "uniform vec2 offset; out vec3 c;\n"
                        "void main() { c = color; gl_Position = vec4(pos + offset, 0, 1); }\n"));
  glAttachShader(prog, shader(GL_FRAGMENT_SHADER,
                              "#version 310 es\n"
                              "precision mediump float; in vec3 c; out vec4 o;\n"
                              "void main() { o = vec4(c, 1.0); }\n"));
  glLinkProgram(prog);
  GLint off = glGetUniformLocation(prog, "offset");
  GLuint vao = 0, bufs[3] = {};
  glGenVertexArrays(1, &vao);
  glGenBuffers(3, bufs);
  const GLuint vbo = bufs[0], ebo = bufs[1], cmds = bufs[2];
  for (int f = 0; f < frames; ++f) {
    glClearColor(0.2f, 0.1f + 0.01f * static_cast<float>(f % 30), 0.3f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(prog);
    glBindVertexArray(vao);
    std::vector<float> v;  // three rings of 14 vertices
    for (int r = 0; r < 3; ++r) ring(v, -0.6f + 0.6f * static_cast<float>(r), f + 5 * r);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * 4), v.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 20, nullptr);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 20, reinterpret_cast<void*>(8));
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    std::vector<GLushort> idx;
    for (GLushort i = 1; i + 1 < 14; ++i)
      idx.insert(idx.end(), {0, i, static_cast<GLushort>(i + 1)});
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 2), idx.data(),
                 GL_STREAM_DRAW);
    // An arrays command (a ring chosen by the frame, part of its fan), then an elements one.
    const GLuint c[9] = {static_cast<GLuint>(6 + f % 9),
                         1,
                         static_cast<GLuint>(14 * (f % 3)),
                         0,
                         static_cast<GLuint>(3 * (4 + f % 9)),
                         1,
                         0,
                         static_cast<GLuint>(14 * ((f + 1) % 3)),
                         0};
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, cmds);
    glBufferData(GL_DRAW_INDIRECT_BUFFER, sizeof c, c, GL_STREAM_DRAW);
    glUniform2f(off, 0.0f, 0.5f);
    glDrawArraysIndirect(GL_TRIANGLE_FAN, nullptr);
    glUniform2f(off, 0.0f, -0.5f);
    glDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_SHORT, reinterpret_cast<void*>(16));
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "gles31_indirect: GL error 0x%04X in frame %d\n", e, f);
      return 1;
    }
    // The same arrays command over client-memory vertices: refused by GLES 3.1.
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 20, v.data());
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 20, v.data() + 2);
    glDrawArraysIndirect(GL_TRIANGLE_FAN, nullptr);
    if (GLenum e = glGetError(); e != GL_INVALID_OPERATION) {
      std::fprintf(stderr,
                   "gles31_indirect: an indirect draw over client memory gave 0x%04X in frame "
                   "%d, not GL_INVALID_OPERATION\n",
                   e, f);
      return 1;
    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "gles31_indirect: GL error 0x%04X after frame %d\n", e, f);
      return 1;
    }
    window.swap();
  }
  return 0;
}
