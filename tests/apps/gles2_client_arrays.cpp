// gles2_client_arrays: an EGL + GLES 2.0 program (X11 window) that draws from client-memory
// vertex arrays, with glDrawArrays and with glDrawElements from client indices, the vertices
// rewritten every frame; GLES 2 has no fixed-function arrays, no primitive restart and no
// divisors, so the shim's draw-time queries must stay within what GLES 2 accepts (checked:
// glGetError after every frame). A third draw takes its indices from an element buffer while
// the vertices (other ones) stay in client memory: GLES has no glGetBufferSubData, so the shim
// reads the indices back through a read mapping to find the vertex range. Same command line as
// gl_features, one mode:
//   gles2_client_arrays client-arrays [FRAMES]
#include <GLES2/gl2.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "gles_window.h"

namespace {

GLuint shader(GLenum type, const char* src) {
  return gles_app::shader("gles2_client_arrays", type, src);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "client-arrays") != 0) {
    std::fprintf(stderr, "usage: gles2_client_arrays client-arrays [FRAMES]\n");
    return 2;
  }
  int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) return 2;
  gles_app::Window window("gles2_client_arrays", 2, 0);
  GLuint prog = glCreateProgram();
  glAttachShader(
      prog, shader(GL_VERTEX_SHADER,
                   "attribute vec2 pos; attribute vec3 color; varying vec3 c;\n"
                   "uniform vec2 offset;\n"
                   "void main() { c = color; gl_Position = vec4(pos + offset, 0.0, 1.0); }\n"));
  glAttachShader(prog, shader(GL_FRAGMENT_SHADER,
                              "precision mediump float; varying vec3 c;\n"
                              "void main() { gl_FragColor = vec4(c, 1.0); }\n"));
  glBindAttribLocation(prog, 0, "pos");
  glBindAttribLocation(prog, 1, "color");
  glLinkProgram(prog);
  GLint off = glGetUniformLocation(prog, "offset");
  GLuint ebo = 0;
  glGenBuffers(1, &ebo);
  for (int f = 0; f < frames; ++f) {
    glClearColor(0.2f, 0.1f + 0.01f * static_cast<float>(f % 30), 0.3f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(prog);
    std::vector<float> v;  // x, y, r, g, b: 4 unused vertices, then a fan of 20
    for (int i = 0; i < 4; ++i) v.insert(v.end(), {9, 9, 0, 0, 0});
    v.insert(v.end(), {0, 0, 1, 1, 1});
    for (int i = 0; i <= 18; ++i) {
      float a = 6.2831853f * static_cast<float>(i) / 18.0f + 0.07f * static_cast<float>(f);
      v.insert(v.end(), {0.4f * std::cos(a), 0.4f * std::sin(a), 0.5f + 0.5f * std::sin(a),
                         static_cast<float>(i % 3) / 2.0f, 0.5f});
    }
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 20, v.data());
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 20, v.data() + 2);
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glUniform2f(off, -0.45f, 0.0f);
    glDrawArrays(GL_TRIANGLE_FAN, 4, 20);
    std::vector<GLushort> idx;
    for (GLushort i = 6; i + 1 < 24; i += 2)
      idx.insert(idx.end(), {4, i, static_cast<GLushort>(i + 1)});
    glUniform2f(off, 0.45f, 0.0f);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(idx.size()), GL_UNSIGNED_SHORT, idx.data());
    // Other vertices (half the size, colours turned), indices from an element buffer rewritten
    // every frame, drawn from an offset that moves: only part of the fan, so only the vertices
    // those indices name are captured.
    std::vector<float> w;
    for (size_t i = 0; i + 4 < v.size(); i += 5)
      w.insert(w.end(), {0.5f * v[i], 0.5f * v[i + 1], v[i + 4], v[i + 2], v[i + 3]});
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 20, w.data());
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 20, w.data() + 2);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 2), idx.data(),
                 GL_STREAM_DRAW);
    glUniform2f(off, 0.0f, 0.5f);
    const int skip = 3 * (f % 4);  // indices skipped at the start (0 to 3 triangles)
    glDrawElements(GL_TRIANGLES, 12, GL_UNSIGNED_SHORT,
                   reinterpret_cast<const void*>(static_cast<uintptr_t>(2 * skip)));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "gles2_client_arrays: GL error 0x%04X in frame %d\n", e, f);
      return 1;
    }
    window.swap();
  }
  return 0;
}
