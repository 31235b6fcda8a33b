// gl_features: small GL programs of the project's own, one per feature the stream must carry
// (issue 3, "What must be shown" 2). Each mode draws FRAMES frames into a 64x64 GLX window,
// the picture changing every frame, so tests/e2e/gl_features.sh can record it under the
// shim, replay it and compare the master's frames with the replay's pixel for pixel.
//
//   gl_features MODE [FRAMES]      MODE: client-arrays, restart, map-range, persistent, ubo,
//                                  instancing, pbo-unpack, tex-array, dsa, readpixels,
//                                  shared-contexts, fixed-arrays, churn, multidraw,
//                                  multidraw-elements, indirect-count, indirect-client-arrays,
//                                  indirect-client-commands, indirect-client-memory,
//                                  render-targets, render-targets-blit, call-lists
//   churn: objects come and go all the time (a rolling set of textures and buffers, a
//   program rebuilt every 100 frames), for the state journal's size over long runs.
//
// Exit 0 after FRAMES swaps, 2 on a bad argument, 1 when GL lacks what the mode needs or
// glGetError reports an error after a frame.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include "gl_shader.h"
#include "glx_window.h"

namespace {

constexpr int kSize = 64;
Display* g_dpy = nullptr;
Window g_win = 0;
GLXContext g_ctx = nullptr, g_ctx2 = nullptr;

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "gl_features: %s\n", what);
  std::exit(1);
}

using CreateAttribs = GLXContext (*)(Display*, GLXFBConfig, GLXContext, Bool, const int*);

void openWindow(bool two_contexts) {
  const glx_window::Opened w = glx_window::open("gl_features", kSize, true, false);
  g_dpy = w.dpy;
  g_win = w.win;
  auto create = reinterpret_cast<CreateAttribs>(
      glXGetProcAddressARB(reinterpret_cast<const GLubyte*>("glXCreateContextAttribsARB")));
  int ctx_attrs[] = {GLX_CONTEXT_MAJOR_VERSION_ARB,
                     4,
                     GLX_CONTEXT_MINOR_VERSION_ARB,
                     5,
                     GLX_CONTEXT_PROFILE_MASK_ARB,
                     GLX_CONTEXT_COMPATIBILITY_PROFILE_BIT_ARB,
                     None};
  if (create) g_ctx = create(g_dpy, w.cfg, nullptr, True, ctx_attrs);
  if (!g_ctx) g_ctx = glXCreateNewContext(g_dpy, w.cfg, GLX_RGBA_TYPE, nullptr, True);
  if (!g_ctx) die("cannot create a GL context");
  if (two_contexts) {
    g_ctx2 = create ? create(g_dpy, w.cfg, g_ctx, True, ctx_attrs)
                    : glXCreateNewContext(g_dpy, w.cfg, GLX_RGBA_TYPE, g_ctx, True);
    if (!g_ctx2) die("cannot create a second, sharing context");
  }
  glXMakeCurrent(g_dpy, g_win, g_ctx);
  glViewport(0, 0, kSize, kSize);
}

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("gl_features", type, src);
}

GLuint program(const char* vs, const char* fs) {
  GLuint p = glCreateProgram();
  glAttachShader(p, shader(GL_VERTEX_SHADER, vs));
  glAttachShader(p, shader(GL_FRAGMENT_SHADER, fs));
  glBindAttribLocation(p, 0, "pos");
  glBindAttribLocation(p, 1, "color");
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) die("program does not link");
  return p;
}

// Position (vec2) + colour (vec3) per vertex, or an instance offset (attribute 2).
const char* kVs =
    "#version 330\n"
    "in vec2 pos; in vec3 color; layout(location = 2) in vec2 shift;\n"
    "uniform vec2 offset; out vec3 c;\n"
    "void main() { c = color; gl_Position = vec4(pos + offset + shift, 0.0, 1.0); }\n";
const char* kFs =
    "#version 330\n"
    "in vec3 c; out vec4 o;\n"
    "void main() { o = vec4(c, 1.0); }\n";

struct V {
  float x, y, r, g, b;
};

// A ring of n triangles as a triangle fan around (cx, cy), colours moving with the frame.
std::vector<V> ring(int n, float cx, float cy, float rad, int frame) {
  std::vector<V> v;
  v.push_back({cx, cy, 1, 1, 1});
  for (int i = 0; i <= n; ++i) {
    float a = 6.2831853f * static_cast<float>(i) / static_cast<float>(n) +
              0.05f * static_cast<float>(frame);
    v.push_back({cx + rad * std::cos(a), cy + rad * std::sin(a),
                 0.5f + 0.5f * std::sin(a + 0.1f * static_cast<float>(frame)),
                 0.5f + 0.5f * std::cos(a), static_cast<float>(i % 3) / 2.0f});
  }
  return v;
}

// The triangles of `rings` 12-triangle fans as GL_TRIANGLES indices (0, i, i + 1 of each
// ring's 14 vertices, every ring from index 0: a draw picks its ring by base vertex), uploaded
// to `ebo` as GL_ELEMENT_ARRAY_BUFFER (left bound).
void uploadFanIndices(GLuint ebo, int rings) {
  std::vector<GLuint> idx;
  for (int r = 0; r < rings; ++r)
    for (GLuint i = 1; i + 1 < 14; ++i) {
      idx.push_back(0);
      idx.push_back(i);
      idx.push_back(i + 1);
    }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 4), idx.data(),
               GL_STREAM_DRAW);
}

// Array commands followed by element commands in one GL_DRAW_INDIRECT_BUFFER `buffer` (left
// bound): the element commands start at sizeof(arrays).
template <class A, class E>
void uploadCommands(GLuint buffer, const A& arrays, const E& elements) {
  std::vector<uint8_t> blob(sizeof arrays + sizeof elements);
  std::memcpy(blob.data(), &arrays, sizeof arrays);
  std::memcpy(blob.data() + sizeof arrays, &elements, sizeof elements);
  glBindBuffer(GL_DRAW_INDIRECT_BUFFER, buffer);
  glBufferData(GL_DRAW_INDIRECT_BUFFER, static_cast<GLsizeiptr>(blob.size()), blob.data(),
               GL_STREAM_DRAW);
}

void attribs(const V* base) {
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(V), &base->x);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(V), &base->r);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
}
void attribOffsets() {
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(V), nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(V),
                        reinterpret_cast<void*>(2 * sizeof(float)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
}

void clear(int frame) {
  glClearColor(0.1f + 0.01f * static_cast<float>(frame % 20), 0.2f, 0.3f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

// ---- modes: setup() once, frame(f) per frame

// Client arrays: glDrawArrays with first > 0 from client memory rewritten every frame, and
// glDrawElements with client indices (not starting at 0), then with an element buffer
// while the vertices stay in client memory.
struct ClientArrays {
  GLuint prog = 0, ebo = 0;
  GLint off = -1;
  std::vector<V> verts;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenBuffers(1, &ebo);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    verts = ring(24, 0, 0, 0.4f, f);
    std::vector<V> padded(10, V{9, 9, 0, 0, 0});  // 10 unused vertices before the fan
    padded.insert(padded.end(), verts.begin(), verts.end());
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(padded.data());
    glUniform2f(off, -0.45f, 0.45f);
    glDrawArrays(GL_TRIANGLE_FAN, 10, static_cast<GLsizei>(verts.size()));
    // Indexed from client memory: triangles of vertices 12..30 only.
    std::vector<GLushort> idx;
    for (int i = 12; i + 2 < 31; i += 3) {
      idx.push_back(static_cast<GLushort>(10));
      idx.push_back(static_cast<GLushort>(i));
      idx.push_back(static_cast<GLushort>(i + 1));
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glUniform2f(off, 0.45f, 0.45f);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(idx.size()), GL_UNSIGNED_SHORT, idx.data());
    // Indices in an element buffer, vertices still in client memory.
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 2), idx.data(),
                 GL_STREAM_DRAW);
    glUniform2f(off, 0.0f, -0.45f);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(idx.size() - 3), GL_UNSIGNED_SHORT,
                   reinterpret_cast<void*>(6));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  }
};

// Primitive restart: triangle strips from client memory separated by the restart index
// (0xFFFF, and the fixed index with GL_PRIMITIVE_RESTART_FIXED_INDEX): the shim must skip it
// when it looks for the largest index, or it reads 65535 vertices past the array.
struct Restart {
  GLuint prog = 0;
  GLint off = -1;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    std::vector<V> v;
    for (int s = 0; s < 4; ++s)
      for (int i = 0; i < 8; ++i) {
        float x = -0.9f + 0.25f * static_cast<float>(i),
              y = -0.8f + 0.4f * static_cast<float>(s) + 0.2f * static_cast<float>(i % 2);
        v.push_back({x + 0.01f * static_cast<float>(f % 10), y,
                     static_cast<float>((i * 30 + f * 5) % 255) / 255.0f,
                     static_cast<float>(s) / 3.0f, 0.5f});
      }
    std::vector<GLushort> idx;
    for (int s = 0; s < 4; ++s) {
      for (int i = 0; i < 8; ++i) idx.push_back(static_cast<GLushort>(s * 8 + i));
      idx.push_back(0xFFFF);
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(v.data());
    glUniform2f(off, 0, 0);
    if (f % 2 == 0) {
      glEnable(GL_PRIMITIVE_RESTART);
      glPrimitiveRestartIndex(0xFFFF);
    } else {
      glEnable(GL_PRIMITIVE_RESTART_FIXED_INDEX);
    }
    glDrawElements(GL_TRIANGLE_STRIP, static_cast<GLsizei>(idx.size()), GL_UNSIGNED_SHORT,
                   idx.data());
    glDisable(GL_PRIMITIVE_RESTART);
    glDisable(GL_PRIMITIVE_RESTART_FIXED_INDEX);
  }
};

// glMapBufferRange with GL_MAP_FLUSH_EXPLICIT_BIT: only what is flushed must reach the slave
// (the unflushed part is written too, but GL leaves it undefined, so it is rewritten below
// identically on both sides); plus glMapBuffer(GL_WRITE_ONLY) of a whole buffer.
struct MapRange {
  GLuint prog = 0, vbo = 0, vbo2 = 0, vao = 0;
  GLint off = -1;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    auto v = ring(32, 0, 0, 0.4f, 0);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(V)), v.data(),
                 GL_DYNAMIC_DRAW);
    glGenBuffers(1, &vbo2);
    glBindBuffer(GL_ARRAY_BUFFER, vbo2);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(V)), v.data(),
                 GL_DYNAMIC_DRAW);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    auto v = ring(32, 0, 0, 0.4f, f);
    GLsizeiptr bytes = static_cast<GLsizeiptr>(v.size() * sizeof(V));
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    // Map vertices 5.. and flush two pieces of it (everything from 5 on, in two flushes).
    GLintptr from = 5 * sizeof(V);
    auto* p = static_cast<V*>(glMapBufferRange(
        GL_ARRAY_BUFFER, from, bytes - from,
        GL_MAP_WRITE_BIT | GL_MAP_FLUSH_EXPLICIT_BIT | GL_MAP_INVALIDATE_RANGE_BIT));
    if (!p) die("glMapBufferRange failed");
    std::memcpy(p, v.data() + 5, static_cast<size_t>(bytes - from));
    GLsizeiptr half = 10 * sizeof(V);
    glFlushMappedBufferRange(GL_ARRAY_BUFFER, 0, half);
    glFlushMappedBufferRange(GL_ARRAY_BUFFER, half, bytes - from - half);
    glUnmapBuffer(GL_ARRAY_BUFFER);
    attribOffsets();
    glUniform2f(off, -0.4f, 0.0f);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(v.size()));
    glBindBuffer(GL_ARRAY_BUFFER, vbo2);
    auto* q = static_cast<V*>(glMapBuffer(GL_ARRAY_BUFFER, GL_WRITE_ONLY));
    if (!q) die("glMapBuffer failed");
    auto w = ring(32, 0, 0, 0.3f, 2 * f);
    std::memcpy(q, w.data(), static_cast<size_t>(bytes));
    glUnmapBuffer(GL_ARRAY_BUFFER);
    attribOffsets();
    glUniform2f(off, 0.45f, 0.0f);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(w.size()));
  }
};

// A persistent, coherent mapping (glBufferStorage + GL_MAP_PERSISTENT_BIT | COHERENT),
// mapped once and never unmapped: the program writes vertices through it every frame, two
// draws per frame, the second after rewriting part of the buffer.
struct Persistent {
  GLuint prog = 0, vbo = 0, vao = 0;
  GLint off = -1;
  V* map = nullptr;
  size_t n = 0;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    n = ring(40, 0, 0, 0.4f, 0).size();
    GLbitfield flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
    glBufferStorage(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(n * sizeof(V)), nullptr, flags);
    map = static_cast<V*>(
        glMapBufferRange(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(n * sizeof(V)), flags));
    if (!map) die("persistent glMapBufferRange failed");
    attribOffsets();
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    auto v = ring(40, 0, 0, 0.35f, f);
    std::memcpy(map, v.data(), n * sizeof(V));
    glUniform2f(off, -0.4f, 0.3f);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(n));
    glFinish();  // the first draw has read the buffer before it changes again
    for (size_t i = 1; i < n; i += 3) map[i].r = 1.0f - map[i].r;  // a sparse change
    glUniform2f(off, 0.4f, -0.3f);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(n));
    glFinish();
  }
};

// A uniform block fed by glBufferSubData and by glMapBufferRange, bound by glBindBufferRange.
struct Ubo {
  GLuint prog = 0, ubo = 0, vbo = 0, vao = 0;
  void setup() {
    const char* vs =
        "#version 330\n"
        "in vec2 pos; in vec3 color;\n"
        "layout(std140) uniform Params { vec4 tint; vec4 shift; };\n"
        "out vec3 c;\n"
        "void main() { c = color * tint.rgb; gl_Position = vec4(pos + shift.xy, 0.0, 1.0); }\n";
    prog = program(vs, kFs);
    glUniformBlockBinding(prog, glGetUniformBlockIndex(prog, "Params"), 3);
    glGenBuffers(1, &ubo);
    glBindBuffer(GL_UNIFORM_BUFFER, ubo);
    glBufferData(GL_UNIFORM_BUFFER, 512, nullptr, GL_DYNAMIC_DRAW);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    auto v = ring(20, 0, 0, 0.4f, 0);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(V)), v.data(),
                 GL_STATIC_DRAW);
    attribOffsets();
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    float a[8] = {1.0f, 0.5f + 0.02f * static_cast<float>(f % 25), 0.8f, 1, -0.4f, 0.2f, 0, 0};
    glBindBuffer(GL_UNIFORM_BUFFER, ubo);
    glBufferSubData(GL_UNIFORM_BUFFER, 0, sizeof a, a);
    glBindBufferRange(GL_UNIFORM_BUFFER, 3, ubo, 0, sizeof a);
    glDrawArrays(GL_TRIANGLE_FAN, 0, 22);
    auto* p = static_cast<float*>(glMapBufferRange(GL_UNIFORM_BUFFER, 256, sizeof a,
                                                   GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_RANGE_BIT));
    if (!p) die("UBO map failed");
    float b[8] = {0.3f, 1.0f, 0.01f * static_cast<float>(f % 90), 1, 0.4f, -0.2f, 0, 0};
    std::memcpy(p, b, sizeof b);
    glUnmapBuffer(GL_UNIFORM_BUFFER);
    glBindBufferRange(GL_UNIFORM_BUFFER, 3, ubo, 256, sizeof b);
    glDrawArrays(GL_TRIANGLE_FAN, 0, 22);
  }
};

// Instancing: glDrawArraysInstanced and glDrawElementsInstanced with a per-instance offset
// (divisor 1) from a buffer, then from client memory (the shim sends instances / divisor).
struct Instancing {
  GLuint prog = 0, vbo = 0, inst = 0;
  GLint off = -1;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &inst);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    glUniform2f(off, 0, 0);
    auto v = ring(12, 0, 0, 0.12f, f);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(V)), v.data(),
                 GL_STREAM_DRAW);
    attribOffsets();
    std::vector<float> shifts;
    for (int i = 0; i < 9; ++i) {
      shifts.push_back(-0.6f + 0.6f * static_cast<float>(i % 3) +
                       0.005f * static_cast<float>(f % 7));
      shifts.push_back(-0.6f + 0.6f * static_cast<float>(i / 3));
    }
    glBindBuffer(GL_ARRAY_BUFFER, inst);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(shifts.size() * 4), shifts.data(),
                 GL_STREAM_DRAW);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(2);
    glVertexAttribDivisor(2, 1);
    glDrawArraysInstanced(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(v.size()), 4);
    // Per-instance offsets from client memory, two instances per offset (divisor 2).
    std::vector<float> cshift = {0.3f, 0.3f, -0.3f, 0.3f, 0.0f, -0.1f};
    for (auto& s : cshift) s += 0.003f * static_cast<float>(f % 11);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, cshift.data());
    glVertexAttribDivisor(2, 2);
    std::vector<GLubyte> idx;
    for (size_t i = 1; i + 1 < v.size(); ++i) {
      idx.push_back(0);
      idx.push_back(static_cast<GLubyte>(i));
      idx.push_back(static_cast<GLubyte>(i + 1));
    }
    glDrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(idx.size()), GL_UNSIGNED_BYTE,
                            idx.data(), 6);
    glVertexAttribDivisor(2, 0);
    glDisableVertexAttribArray(2);
  }
};

// Multi and indirect draws: several rings drawn by one call each way. glMultiDrawArrays from
// client memory and from a buffer; glDrawArraysIndirect, glDrawElementsIndirect,
// glMultiDrawArraysIndirect and glMultiDrawElementsIndirect with their commands in a
// GL_DRAW_INDIRECT_BUFFER rewritten every frame (so what is drawn changes with the frame).
struct MultiDraw {
  GLuint prog = 0, vao = 0, vbo = 0, ebo = 0, cmds = 0;
  GLint off = -1;
  struct ArraysCmd {
    GLuint count, instances, first, base_instance;
  };
  struct ElementsCmd {
    GLuint count, instances, first_index;
    GLint base_vertex;
    GLuint base_instance;
  };
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ebo);
    glGenBuffers(1, &cmds);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    // Four small rings, one after the other in one array: 14 vertices each (fan of 12).
    std::vector<V> all;
    for (int r = 0; r < 4; ++r) {
      auto v = ring(12, -0.55f + 0.37f * static_cast<float>(r), 0.0f, 0.16f, f + 3 * r);
      all.insert(all.end(), v.begin(), v.end());
    }
    GLint firsts[4] = {0, 14, 28, 42};
    GLsizei counts[4] = {14, 14 - (f % 5), 14, 7 + (f % 8)};
    // 1. glMultiDrawArrays from client memory (top row).
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(all.data());
    glUniform2f(off, 0.0f, 0.6f);
    glMultiDrawArrays(GL_TRIANGLE_FAN, firsts, counts, 4);
    // 2. The same from a buffer (second row), skipping the first ring.
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(V)), all.data(),
                 GL_STREAM_DRAW);
    attribOffsets();
    glUniform2f(off, 0.0f, 0.2f);
    glMultiDrawArrays(GL_TRIANGLE_FAN, firsts + 1, counts + 1, 3);
    // 3. Indirect: the commands in a buffer (third row: arrays; bottom row: elements).
    uploadFanIndices(ebo, 4);
    ArraysCmd ac[3] = {{14, 1, 0, 0}, {static_cast<GLuint>(8 + f % 7), 1, 14, 0}, {14, 1, 42, 0}};
    ElementsCmd ec[3] = {{36, 1, 0, 0, 0},
                         {static_cast<GLuint>(3 * (1 + f % 12)), 1, 36, 14, 0},
                         {36, 1, 72, 28, 0}};
    uploadCommands(cmds, ac, ec);
    glUniform2f(off, 0.0f, -0.2f);
    glDrawArraysIndirect(GL_TRIANGLE_FAN, reinterpret_cast<void*>(sizeof(ArraysCmd)));
    glMultiDrawArraysIndirect(GL_TRIANGLE_FAN, nullptr, 1, 0);
    glMultiDrawArraysIndirect(GL_TRIANGLE_FAN, reinterpret_cast<void*>(2 * sizeof(ArraysCmd)), 1,
                              sizeof(ArraysCmd));
    glUniform2f(off, 0.0f, -0.6f);
    glDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, reinterpret_cast<void*>(sizeof ac));
    glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT,
                                reinterpret_cast<void*>(sizeof ac + sizeof(ElementsCmd)), 2,
                                sizeof(ElementsCmd));
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
};

// glMultiDrawElements and glMultiDrawElementsBaseVertex, each draw with its own index list:
// from client memory (u16, GL_PRIMITIVE_RESTART_FIXED_INDEX on and restart indices in the
// lists, so a scan that kept them would read far past the vertices) and from an element
// buffer (the pointers are offsets), the vertices in client memory rewritten every frame and
// only some rings drawn, so the captured vertex range is the union of the draws' ranges.
struct MultiDrawElements {
  GLuint prog = 0, vbo = 0, ebo = 0;
  GLint off = -1;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ebo);
  }
  // Triangles of ring r (14 vertices from `base`), `tris` of its 12, a restart index after
  // every fourth triangle.
  static void ringIndices(std::vector<GLushort>& out, GLushort base, int tris) {
    for (int i = 1; i <= tris; ++i) {
      out.push_back(base);
      out.push_back(static_cast<GLushort>(base + i));
      out.push_back(static_cast<GLushort>(base + i + 1));
      if (i % 4 == 0) out.push_back(0xFFFF);
    }
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    glEnable(GL_PRIMITIVE_RESTART_FIXED_INDEX);
    // Six rings of 14 vertices, one after the other; 8 unused vertices after them.
    std::vector<V> all;
    for (int r = 0; r < 6; ++r) {
      auto v = ring(12, -0.65f + 0.26f * static_cast<float>(r), 0.0f, 0.12f, f + 2 * r);
      all.insert(all.end(), v.begin(), v.end());
    }
    all.insert(all.end(), 8, V{9, 9, 0, 0, 0});
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(all.data());
    // 1. glMultiDrawElements, client indices: rings 1, 3 and 4 (top row).
    std::vector<GLushort> a, b, c;
    ringIndices(a, 14, 12);
    ringIndices(b, 42, 3 + f % 10);
    ringIndices(c, 56, 12 - f % 6);
    const void* lists[3] = {a.data(), b.data(), c.data()};
    GLsizei counts[3] = {static_cast<GLsizei>(a.size()), static_cast<GLsizei>(b.size()),
                         static_cast<GLsizei>(c.size())};
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glUniform2f(off, 0.0f, 0.6f);
    glMultiDrawElements(GL_TRIANGLES, counts, GL_UNSIGNED_SHORT, lists, 3);
    // 2. glMultiDrawElements from an element buffer (second row): the same lists one after
    // the other in the buffer, drawn in another order; the vertices stay in client memory.
    std::vector<GLushort> packed = a;
    packed.insert(packed.end(), b.begin(), b.end());
    packed.insert(packed.end(), c.begin(), c.end());
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(packed.size() * 2), packed.data(),
                 GL_STREAM_DRAW);
    const void* offsets[2] = {reinterpret_cast<void*>((a.size() + b.size()) * 2),
                              reinterpret_cast<void*>(a.size() * 2)};
    GLsizei counts2[2] = {counts[2], counts[1]};
    glUniform2f(off, 0.0f, 0.2f);
    glMultiDrawElements(GL_TRIANGLES, counts2, GL_UNSIGNED_SHORT, offsets, 2);
    // 3. glMultiDrawElementsBaseVertex, client indices of ring 0 moved by each base vertex
    // (third row: rings 2, 5 and 0, the last with fewer triangles each frame).
    std::vector<GLushort> z, y;
    ringIndices(z, 0, 12);
    ringIndices(y, 0, 1 + f % 12);
    const void* lists3[3] = {z.data(), z.data(), y.data()};
    GLsizei counts3[3] = {static_cast<GLsizei>(z.size()), static_cast<GLsizei>(z.size()),
                          static_cast<GLsizei>(y.size())};
    GLint bases[3] = {28, 70, 0};
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glUniform2f(off, 0.0f, -0.2f);
    glMultiDrawElementsBaseVertex(GL_TRIANGLES, counts3, GL_UNSIGNED_SHORT, lists3, 3, bases);
    // 4. glMultiDrawElementsBaseVertex from the element buffer, vertices in a buffer too
    // (bottom row).
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(V)), all.data(),
                 GL_STREAM_DRAW);
    attribOffsets();
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    const void* offsets4[2] = {nullptr, nullptr};
    GLsizei counts4[2] = {counts[0], counts[0]};
    GLint bases4[2] = {14 * (f % 2), 42};  // list a (ring 1) on ring 1 or 2, and on ring 4
    glUniform2f(off, 0.0f, -0.6f);
    glMultiDrawElementsBaseVertex(GL_TRIANGLES, counts4, GL_UNSIGNED_SHORT, offsets4, 2, bases4);
    glDisable(GL_PRIMITIVE_RESTART_FIXED_INDEX);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
};

// glMultiDrawArraysIndirectCount and glMultiDrawElementsIndirectCount (GL 4.6, here through
// ARB_indirect_parameters): the commands in a GL_DRAW_INDIRECT_BUFFER, the draw counts in a
// GL_PARAMETER_BUFFER, both rewritten every frame (counts 1..4, bounded by maxdrawcount 3 in
// one of the calls).
struct IndirectCount {
  GLuint prog = 0, vbo = 0, ebo = 0, cmds = 0, params = 0;
  GLint off = -1;
  PFNGLMULTIDRAWARRAYSINDIRECTCOUNTARBPROC arrays = nullptr;
  PFNGLMULTIDRAWELEMENTSINDIRECTCOUNTARBPROC elements = nullptr;
  struct ArraysCmd {
    GLuint count, instances, first, base_instance;
  };
  struct ElementsCmd {
    GLuint count, instances, first_index;
    GLint base_vertex;
    GLuint base_instance;
  };
  void setup() {
    const char* ext = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    bool core46 = major > 4 || (major == 4 && minor >= 6);
    if (!core46 && !(ext && std::strstr(ext, "GL_ARB_indirect_parameters")))
      die("indirect-count needs GL 4.6 or GL_ARB_indirect_parameters");
    auto get = [&](const char* core, const char* arb) {
      return glXGetProcAddressARB(reinterpret_cast<const GLubyte*>(core46 ? core : arb));
    };
    arrays = reinterpret_cast<PFNGLMULTIDRAWARRAYSINDIRECTCOUNTARBPROC>(
        get("glMultiDrawArraysIndirectCount", "glMultiDrawArraysIndirectCountARB"));
    elements = reinterpret_cast<PFNGLMULTIDRAWELEMENTSINDIRECTCOUNTARBPROC>(
        get("glMultiDrawElementsIndirectCount", "glMultiDrawElementsIndirectCountARB"));
    if (!arrays || !elements) die("no glMultiDraw*IndirectCount entry points");
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ebo);
    glGenBuffers(1, &cmds);
    glGenBuffers(1, &params);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    std::vector<V> all;
    for (int r = 0; r < 4; ++r) {
      auto v = ring(12, -0.55f + 0.37f * static_cast<float>(r), 0.0f, 0.16f, f + 3 * r);
      all.insert(all.end(), v.begin(), v.end());
    }
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(V)), all.data(),
                 GL_STREAM_DRAW);
    attribOffsets();
    uploadFanIndices(ebo, 1);
    // Four array commands (rings 3, 0, 2, 1) and four element commands (rings by base vertex).
    ArraysCmd ac[4] = {
        {14, 1, 42, 0}, {static_cast<GLuint>(6 + f % 9), 1, 0, 0}, {14, 1, 28, 0}, {14, 1, 14, 0}};
    ElementsCmd ec[4] = {{36, 1, 0, 14, 0},
                         {static_cast<GLuint>(3 * (1 + f % 12)), 1, 0, 42, 0},
                         {36, 1, 0, 0, 0},
                         {36, 1, 0, 28, 0}};
    uploadCommands(cmds, ac, ec);
    // Draw counts: 8 bytes of padding, then the arrays' and the elements' counts.
    GLuint counts[4] = {0xDEAD, 0xBEEF, static_cast<GLuint>(1 + f % 4),
                        static_cast<GLuint>(1 + (f / 2) % 4)};
    glBindBuffer(GL_PARAMETER_BUFFER_ARB, params);
    glBufferData(GL_PARAMETER_BUFFER_ARB, sizeof counts, counts, GL_STREAM_DRAW);
    glUniform2f(off, 0.0f, 0.45f);
    arrays(GL_TRIANGLE_FAN, nullptr, 8, 4, 0);
    glUniform2f(off, 0.0f, 0.0f);
    arrays(GL_TRIANGLE_FAN, reinterpret_cast<void*>(sizeof(ArraysCmd)), 12, 3, sizeof(ArraysCmd));
    glUniform2f(off, 0.0f, -0.45f);
    elements(GL_TRIANGLES, GL_UNSIGNED_INT, reinterpret_cast<void*>(sizeof ac), 12, 3,
             sizeof(ElementsCmd));
    glBindBuffer(GL_PARAMETER_BUFFER_ARB, 0);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
};

// Indirect draws over client-memory vertex arrays (compatibility profile): the vertices are
// in the program's memory, rewritten every frame, and only the commands (in a
// GL_DRAW_INDIRECT_BUFFER, the counts in a GL_PARAMETER_BUFFER) say which ones are drawn, so
// the shim reads the commands back to capture the right range. glDrawArraysIndirect,
// glMultiDrawElementsIndirect with padded commands and base vertices, and both *IndirectCount
// draws.
struct IndirectClientArrays {
  IndirectCount ic;  // its entry points
  GLuint ebo = 0, cmds = 0, params = 0;
  struct ElementsCmdPadded {
    GLuint count, instances, first_index;
    GLint base_vertex;
    GLuint base_instance, pad;
  };
  void setup() {
    ic.setup();
    ebo = ic.ebo;
    cmds = ic.cmds;
    params = ic.params;
  }
  void frame(int f) {
    clear(f);
    glUseProgram(ic.prog);
    // Six rings of 14 vertices after 5 unused ones, 7 unused after them.
    std::vector<V> all(5, V{9, 9, 0, 0, 0});
    for (int r = 0; r < 6; ++r) {
      auto v = ring(12, -0.65f + 0.26f * static_cast<float>(r), 0.0f, 0.12f, f + 2 * r);
      all.insert(all.end(), v.begin(), v.end());
    }
    all.insert(all.end(), 7, V{9, 9, 0, 0, 0});
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(all.data());
    uploadFanIndices(ebo, 1);
    auto ring0 = [](int r) { return static_cast<GLuint>(5 + 14 * r); };
    // Array commands: ring 1 + f % 4 (first row); rings 4, 0 and 5 (counted, third row).
    IndirectCount::ArraysCmd ac[4] = {{14, 1, ring0(1 + f % 4), 0},
                                      {14, 1, ring0(4), 0},
                                      {static_cast<GLuint>(5 + f % 10), 1, ring0(0), 0},
                                      {14, 1, ring0(5), 0}};
    // Elements commands (padded to 24 bytes): rings 2 and 3 - f % 3 (second row); rings 1, 5
    // and 0 (counted, bottom row).
    ElementsCmdPadded ec[5] = {
        {36, 1, 0, static_cast<GLint>(ring0(2)), 0, 0},
        {static_cast<GLuint>(3 * (2 + f % 11)), 1, 0, static_cast<GLint>(ring0(3 - f % 3)), 0, 0},
        {36, 1, 0, static_cast<GLint>(ring0(1)), 0, 0},
        {36, 1, 0, static_cast<GLint>(ring0(5)), 0, 0},
        {18, 1, 0, static_cast<GLint>(ring0(0)), 0, 0}};
    uploadCommands(cmds, ac, ec);
    GLuint counts[2] = {static_cast<GLuint>(1 + f % 3), static_cast<GLuint>(1 + (f + 1) % 3)};
    glBindBuffer(GL_PARAMETER_BUFFER_ARB, params);
    glBufferData(GL_PARAMETER_BUFFER_ARB, sizeof counts, counts, GL_STREAM_DRAW);
    glUniform2f(ic.off, 0.0f, 0.6f);
    glDrawArraysIndirect(GL_TRIANGLE_FAN, nullptr);
    glUniform2f(ic.off, 0.0f, 0.2f);
    glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, reinterpret_cast<void*>(sizeof ac),
                                2, sizeof(ElementsCmdPadded));
    glUniform2f(ic.off, 0.0f, -0.2f);
    ic.arrays(GL_TRIANGLE_FAN, reinterpret_cast<void*>(sizeof(IndirectCount::ArraysCmd)), 0, 3, 0);
    glUniform2f(ic.off, 0.0f, -0.6f);
    ic.elements(GL_TRIANGLES, GL_UNSIGNED_INT,
                reinterpret_cast<void*>(sizeof ac + 2 * sizeof(ElementsCmdPadded)), 4, 3,
                sizeof(ElementsCmdPadded));
    glBindBuffer(GL_PARAMETER_BUFFER_ARB, 0);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  }
};

// An *IndirectCount draw whose commands are in client memory (no GL_DRAW_INDIRECT_BUFFER
// bound, the count in a GL_PARAMETER_BUFFER): the stream cannot carry it, the shim says so
// once (tests/apps/gl_features_unstreamed.sh). Mesa refuses the draw itself
// (GL_INVALID_OPERATION, taken here so the frame's error check stays for the shim); another
// driver may draw it. A glDrawArrays beside it is streamed as usual.
struct IndirectClientMemory {
  IndirectCount ic;  // its entry points
  GLuint vbo = 0;
  void setup() {
    ic.setup();
    vbo = ic.vbo;
  }
  void frame(int f) {
    clear(f);
    glUseProgram(ic.prog);
    auto v = ring(12, 0.0f, 0.0f, 0.3f, f);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(V)), v.data(),
                 GL_STREAM_DRAW);
    attribOffsets();
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glUniform2f(ic.off, -0.4f, 0.0f);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(v.size()));
    const GLuint count = 1;
    glBindBuffer(GL_PARAMETER_BUFFER_ARB, ic.params);
    glBufferData(GL_PARAMETER_BUFFER_ARB, sizeof count, &count, GL_STREAM_DRAW);
    const GLuint cmd[4] = {static_cast<GLuint>(v.size()), 1, 0, 0};
    glUniform2f(ic.off, 0.4f, 0.0f);
    if (glGetError() != GL_NO_ERROR) die("a GL error before the *IndirectCount draw");
    ic.arrays(GL_TRIANGLE_FAN, cmd, 0, 1, 0);
    GLenum e = glGetError();
    if (e != GL_NO_ERROR && e != GL_INVALID_OPERATION) die("an unexpected *IndirectCount error");
    if (f == 0)
      std::fprintf(stderr, "gl_features: *IndirectCount from client memory: %s\n",
                   e == GL_NO_ERROR ? "drawn" : "GL_INVALID_OPERATION");
    glBindBuffer(GL_PARAMETER_BUFFER_ARB, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
};

// Indirect draws with their commands in client memory (compatibility profile, no
// GL_DRAW_INDIRECT_BUFFER bound): glDrawArraysIndirect, glMultiDrawArraysIndirect (packed, and
// 20 bytes apart), glDrawElementsIndirect and glMultiDrawElementsIndirect (packed, and padded
// to 24 bytes, base vertices), the commands rewritten every frame, over vertices in a buffer
// and in client memory (rewritten every frame too); the elements come from an element buffer,
// as GL requires. The record carries the commands' bytes, and over client vertices the shim
// reads the commands from client memory to capture the vertices they draw.
struct IndirectClientCommands {
  GLuint prog = 0, vbo = 0, ebo = 0;
  GLint off = -1;
  struct ArraysCmd {
    GLuint count, instances, first, base_instance;
  };
  struct ArraysCmdPadded {
    GLuint count, instances, first, base_instance, pad;
  };
  struct ElementsCmd {
    GLuint count, instances, first_index;
    GLint base_vertex;
    GLuint base_instance;
  };
  struct ElementsCmdPadded {
    ElementsCmd c;
    GLuint pad;
  };
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ebo);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    // Six rings of 14 vertices after 5 unused ones, 7 unused after them: one set in the
    // buffer, another (smaller, turning the other way) in client memory, so a slave that
    // missed the client vertices would draw the buffer's.
    auto rings = [&](float rad, int phase) {
      std::vector<V> all(5, V{9, 9, 0, 0, 0});
      for (int r = 0; r < 6; ++r) {
        auto v = ring(12, -0.65f + 0.26f * static_cast<float>(r), 0.0f, rad, phase + 2 * r);
        all.insert(all.end(), v.begin(), v.end());
      }
      all.insert(all.end(), 7, V{9, 9, 0, 0, 0});
      return all;
    };
    const std::vector<V> all = rings(0.11f, f), client = rings(0.08f, 40 - f);
    std::vector<GLushort> idx;  // one ring's fan as 12 triangles (36 indices)
    for (GLushort i = 1; i + 1 < 14; ++i)
      idx.insert(idx.end(), {0, i, static_cast<GLushort>(i + 1)});
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 2), idx.data(),
                 GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(V)), all.data(),
                 GL_STREAM_DRAW);
    auto ring0 = [](int r) { return static_cast<GLuint>(5 + 14 * r); };
    auto cnt = [&](int k) { return static_cast<GLuint>(6 + (f + k) % 9); };  // 6..14 vertices
    auto ecnt = [&](int k) { return 3 * (cnt(k) - 2); };  // 12..36 indices of the 36
    // Top row, buffer vertices: one arrays command, then two packed.
    attribOffsets();
    glUniform2f(off, 0.0f, 0.6f);
    const ArraysCmd one = {cnt(0), 1, ring0(f % 6), 0};
    glDrawArraysIndirect(GL_TRIANGLE_FAN, &one);
    const ArraysCmd two[2] = {{14, 1, ring0((f + 2) % 6), 0}, {cnt(3), 1, ring0((f + 4) % 6), 0}};
    glMultiDrawArraysIndirect(GL_TRIANGLE_FAN, two, 2, 0);
    // Second row, client vertices: three arrays commands 20 bytes apart (the first ring
    // changes, so the captured range does too).
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(client.data());
    glUniform2f(off, 0.0f, 0.2f);
    const ArraysCmdPadded three[3] = {{cnt(1), 1, ring0(f % 3), 0, 0xDEAD},
                                      {14, 1, ring0(3), 0, 0xDEAD},
                                      {cnt(5), 1, ring0(5), 0, 0xDEAD}};
    glMultiDrawArraysIndirect(GL_TRIANGLE_FAN, three, 3, sizeof(ArraysCmdPadded));
    // Third row, client vertices: one elements command, then two padded to 24 bytes.
    glUniform2f(off, 0.0f, -0.2f);
    const ElementsCmd e1 = {ecnt(2), 1, 0, static_cast<GLint>(ring0(1 + f % 5)), 0};
    glDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_SHORT, &e1);
    const ElementsCmdPadded e2[2] = {{{36, 1, 0, static_cast<GLint>(ring0(0)), 0}, 7},
                                     {{ecnt(4), 1, 0, static_cast<GLint>(ring0(4)), 0}, 7}};
    glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_SHORT, e2, 2, sizeof(ElementsCmdPadded));
    // Bottom row, buffer vertices: three packed elements commands.
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    attribOffsets();
    glUniform2f(off, 0.0f, -0.6f);
    const ElementsCmd e3[3] = {{36, 1, 0, static_cast<GLint>(ring0(2)), 0},
                               {ecnt(6), 1, 0, static_cast<GLint>(ring0((f + 3) % 6)), 0},
                               {18, 1, 18, static_cast<GLint>(ring0(5)), 0}};
    glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_SHORT, e3, 3, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
};

// A textured quad shader: sampler2D, or sampler2DArray with the layer in `layer`.
const char* kTexVs =
    "#version 330\n"
    "in vec2 pos; out vec2 uv; uniform vec2 offset;\n"
    "void main() { uv = pos * 0.5 + 0.5; gl_Position = vec4(pos * 0.45 + offset, 0.0, 1.0); }\n";
const char* kTexFs =
    "#version 330\n"
    "in vec2 uv; out vec4 o; uniform sampler2D tex;\n"
    "void main() { o = texture(tex, uv); }\n";
const char* kArrFs =
    "#version 330\n"
    "in vec2 uv; out vec4 o; uniform sampler2DArray tex; uniform float layer;\n"
    "void main() { o = texture(tex, vec3(uv, layer)); }\n";

// A unit quad in a buffer of its own, attribute 0, as a triangle strip.
GLuint quadVao() {
  static const float q[] = {-1, -1, 1, -1, -1, 1, 1, 1};
  GLuint vao = 0, vbo = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof q, q, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  return vao;
}

// An RGBA8 picture w x h, moving with the frame.
std::vector<GLubyte> picture(int w, int h, int f, int seed) {
  std::vector<GLubyte> px(static_cast<size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      GLubyte* p = &px[(static_cast<size_t>(y) * w + x) * 4];
      p[0] = static_cast<GLubyte>((x * 16 + f * 7 + seed * 50) & 255);
      p[1] = static_cast<GLubyte>((y * 16 + seed * 30) & 255);
      p[2] = static_cast<GLubyte>(((x ^ y) * 32 + f) & 255);
      p[3] = 255;
    }
  return px;
}

// Pixel uploads with unusual unpack state: alignment 1 with RGB rows of odd width, a row
// length wider than the upload, skip pixels and skip rows, from client memory and from a
// pixel-unpack buffer at an offset.
struct PboUnpack {
  GLuint prog = 0, vao = 0, tex[2] = {0, 0}, pbo = 0;
  GLint off = -1;
  void setup() {
    prog = program(kTexVs, kTexFs);
    off = glGetUniformLocation(prog, "offset");
    vao = quadVao();
    glGenTextures(2, tex);
    for (GLuint t : tex) {
      glBindTexture(GL_TEXTURE_2D, t);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, 13, 11, 0, GL_RGB, GL_UNSIGNED_BYTE, nullptr);
    glBindTexture(GL_TEXTURE_2D, tex[1]);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 16, 16, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glGenBuffers(1, &pbo);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    glBindVertexArray(vao);
    // Client memory: RGB, alignment 1, row length 21, skip 3 pixels and 2 rows.
    std::vector<GLubyte> rgb(21 * 14 * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<GLubyte>((i * 7 + f * 3) & 255);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 21);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 3);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 2);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 13, 11, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
    glUniform2f(off, -0.5f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    // A pixel-unpack buffer: the same kind of state, the data at offset 64 of the buffer.
    auto px = picture(24, 20, f, 1);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo);
    glBufferData(GL_PIXEL_UNPACK_BUFFER, static_cast<GLsizeiptr>(64 + px.size()), nullptr,
                 GL_STREAM_DRAW);
    glBufferSubData(GL_PIXEL_UNPACK_BUFFER, 64, static_cast<GLsizeiptr>(px.size()), px.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 24);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 5);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 1);
    glBindTexture(GL_TEXTURE_2D, tex[1]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 16, 16, GL_RGBA, GL_UNSIGNED_BYTE,
                    reinterpret_cast<void*>(64));
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
    glUniform2f(off, 0.5f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// A 2D texture array (glTexImage3D + glTexSubImage3D of one layer per frame), two layers drawn.
struct TexArray {
  GLuint prog = 0, vao = 0, tex = 0;
  GLint off = -1, layer = -1;
  void setup() {
    prog = program(kTexVs, kArrFs);
    off = glGetUniformLocation(prog, "offset");
    layer = glGetUniformLocation(prog, "layer");
    vao = quadVao();
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    std::vector<GLubyte> all;
    for (int l = 0; l < 4; ++l) {
      auto p = picture(8, 8, 0, l);
      all.insert(all.end(), p.begin(), p.end());
    }
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA8, 8, 8, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 all.data());
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    glBindVertexArray(vao);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    auto p = picture(8, 8, f, 9);
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, f % 4, 8, 8, 1, GL_RGBA, GL_UNSIGNED_BYTE,
                    p.data());
    glUniform1f(layer, static_cast<float>(f % 4));
    glUniform2f(off, -0.5f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glUniform1f(layer, static_cast<float>((f + 1) % 4));
    glUniform2f(off, 0.5f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// Render targets that are not 2D: a cube map (glTexImage2D per face) whose six faces and a 2D
// array (glTexStorage3D) whose two layers
// are drawn into (cleared to their own colours through a framebuffer) in the first frame only,
// then sampled in every frame. Their pixels never travel in the stream, so a wall that joins
// later needs the master's journal to read them back (docs/gl-stream.md "Render targets").
const char* kCubeFs =
    "#version 330\n"
    "in vec2 uv; out vec4 o; uniform samplerCube cube; uniform vec3 axis;\n"
    "void main() { o = texture(cube, normalize(axis + vec3(uv - 0.5, 0.0) * 0.2)); }\n";
struct RenderTargets {
  GLuint cube_prog = 0, arr_prog = 0, vao = 0, cube = 0, arr = 0, fbo = 0;
  GLint cube_off = -1, axis = -1, arr_off = -1, layer = -1;
  void setup() {
    cube_prog = program(kTexVs, kCubeFs);
    cube_off = glGetUniformLocation(cube_prog, "offset");
    axis = glGetUniformLocation(cube_prog, "axis");
    arr_prog = program(kTexVs, kArrFs);
    arr_off = glGetUniformLocation(arr_prog, "offset");
    layer = glGetUniformLocation(arr_prog, "layer");
    vao = quadVao();
    glGenTextures(1, &cube);
    glBindTexture(GL_TEXTURE_CUBE_MAP, cube);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    for (int f = 0; f < 6; ++f)
      glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(f), 0, GL_RGBA8, 16, 16, 0,
                   GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glGenTextures(1, &arr);
    glBindTexture(GL_TEXTURE_2D_ARRAY, arr);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_RGBA8, 16, 16, 2);  // immutable storage
    glGenFramebuffers(1, &fbo);
  }
  void frame(int f) {
    if (f == 0) {  // drawn once
      glBindFramebuffer(GL_FRAMEBUFFER, fbo);
      glViewport(0, 0, 16, 16);
      for (int k = 0; k < 6; ++k) {
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                               GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(k), cube, 0);
        const float fk = static_cast<float>(k);
        glClearColor(0.15f * (fk + 1), k % 2 ? 0.9f : 0.1f, 1.0f - 0.15f * fk, 1);
        glClear(GL_COLOR_BUFFER_BIT);
      }
      for (int l = 0; l < 2; ++l) {
        glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, arr, 0, l);
        glClearColor(l ? 0.9f : 0.2f, 0.5f, l ? 0.1f : 0.8f, 1);
        glClear(GL_COLOR_BUFFER_BIT);
      }
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, kSize, kSize);
    }
    clear(f);
    glBindVertexArray(vao);
    glUseProgram(cube_prog);
    glBindTexture(GL_TEXTURE_CUBE_MAP, cube);
    static const float axes[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    const float* a = axes[f % 6];
    glUniform3f(axis, a[0], a[1], a[2]);
    glUniform2f(cube_off, -0.5f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glUseProgram(arr_prog);
    glBindTexture(GL_TEXTURE_2D_ARRAY, arr);
    glUniform1f(layer, static_cast<float>(f % 2));
    glUniform2f(arr_off, 0.5f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// Render targets a late joiner used to miss (issue 9): renderbuffers (RGBA8, DEPTH_COMPONENT24,
// DEPTH24_STENCIL8, RGB10_A2, R11F_G11F_B10F and RGBA8 with 4 samples), a 4-sample texture
// (glTexStorage2DMultisample), a 3D texture (glTexImage3D), a cube-map array (glTexStorage3D) and
// level 1 of a DSA texture (glCreateTextures, glTextureStorage2D with 2 levels,
// glNamedFramebufferTexture), all drawn into in the first frame only. Every frame then blits them
// onto the window (a slice, a layer-face and a level chosen by the frame), and draws through the
// depth renderbuffers with the depth (and stencil) test on and depth writes off, so the frame-0
// depth and stencil decide what shows.
struct RenderTargetsBlit {
  GLuint prog = 0, fb_draw = 0, fb_ms = 0, fb_depth = 0, fb_tex = 0, fb_stencil = 0, fb_mstex = 0;
  GLuint rb_color = 0, rb_depth = 0, rb_ms = 0, rb_scratch = 0, rb_ds = 0, rb_scratch2 = 0;
  GLuint rb_10 = 0, rb_11f = 0, fb_10 = 0, fb_11f = 0;  // RGB10_A2, R11F_G11F_B10F
  GLuint tex3d = 0, cubes = 0, dsa = 0, tex_ms = 0;
  GLint off = -1;
  static void clearRect(int x, int y, int w, int h, float r, float g, float b) {
    glEnable(GL_SCISSOR_TEST);
    glScissor(x, y, w, h);
    glClearColor(r, g, b, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
  }
  // Two colours, the second in a corner square whose place depends on `k`: each image differs.
  static void pattern(int size, int k, float r, float g, float b) {
    glClearColor(r, g, b, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    clearRect((k * 3) % (size / 2), (k * 5) % (size / 2), size / 2, size / 4, 1 - r, g * 0.5f,
              1 - b);
  }
  void ringAt(float cx, float cy, float rad, int f) {
    auto v = ring(24, cx, cy, rad, f);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(v.data());
    glUniform2f(off, 0, 0);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(v.size()));
  }
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
    glGenRenderbuffers(1, &rb_color);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 32, 32);
    glGenRenderbuffers(1, &rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, 32, 32);
    glGenRenderbuffers(1, &rb_ms);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_ms);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, 32, 32);
    glGenRenderbuffers(1, &rb_scratch);  // the colour of the per-frame depth-tested pass
    glBindRenderbuffer(GL_RENDERBUFFER, rb_scratch);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 32, 32);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glGenFramebuffers(1, &fb_draw);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_draw);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
    glGenFramebuffers(1, &fb_ms);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_ms);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_ms);
    glGenFramebuffers(1, &fb_depth);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_depth);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_scratch);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
    glGenRenderbuffers(1, &rb_ds);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_ds);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, 32, 32);
    glGenRenderbuffers(1, &rb_scratch2);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_scratch2);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 32, 32);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glGenFramebuffers(1, &fb_stencil);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_stencil);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_scratch2);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rb_ds);
    for (auto [rb, fb, fmt] : {std::tuple{&rb_10, &fb_10, GLenum{GL_RGB10_A2}},
                               std::tuple{&rb_11f, &fb_11f, GLenum{GL_R11F_G11F_B10F}}}) {
      glGenRenderbuffers(1, rb);
      glBindRenderbuffer(GL_RENDERBUFFER, *rb);
      glRenderbufferStorage(GL_RENDERBUFFER, fmt, 16, 16);
      glGenFramebuffers(1, fb);
      glBindFramebuffer(GL_FRAMEBUFFER, *fb);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *rb);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glGenTextures(1, &tex_ms);
    glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, tex_ms);
    glTexStorage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, 4, GL_RGBA8, 16, 32, GL_TRUE);
    glGenFramebuffers(1, &fb_mstex);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_mstex);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE, tex_ms,
                           0);
    glGenFramebuffers(1, &fb_tex);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glGenTextures(1, &tex3d);
    glBindTexture(GL_TEXTURE_3D, tex3d);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_RGBA8, 16, 16, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
    glGenTextures(1, &cubes);
    glBindTexture(GL_TEXTURE_CUBE_MAP_ARRAY, cubes);
    glTexStorage3D(GL_TEXTURE_CUBE_MAP_ARRAY, 1, GL_RGBA8, 16, 16, 12);  // two cubes
    glCreateTextures(GL_TEXTURE_2D, 1, &dsa);
    glTextureStorage2D(dsa, 2, GL_RGBA8, 32, 32);
  }
  void drawOnce() {
    glUseProgram(prog);
    glViewport(0, 0, 32, 32);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_draw);  // colour and depth renderbuffers
    glClearColor(0.3f, 0.6f, 0.2f, 1);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    ringAt(-0.2f, 0.1f, 0.6f, 3);
    glDisable(GL_DEPTH_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_stencil);  // depth from one ring, stencil from another
    glClearStencil(0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    ringAt(0.3f, 0.3f, 0.5f, 5);
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    ringAt(-0.4f, -0.3f, 0.45f, 6);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glStencilFunc(GL_ALWAYS, 0, 0xFF);
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_ms);  // multisampled: edges get mixed samples
    glClearColor(0.8f, 0.2f, 0.4f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ringAt(0.2f, -0.1f, 0.7f, 9);
    glViewport(0, 0, 16, 16);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_10);
    pattern(16, 1, 0.6f, 0.3f, 0.1f);
    ringAt(0, 0, 0.6f, 13);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_11f);
    pattern(16, 2, 0.2f, 0.8f, 0.5f);
    ringAt(0.2f, 0, 0.5f, 17);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_mstex);
    glViewport(0, 0, 16, 32);
    glClearColor(0.1f, 0.3f, 0.9f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ringAt(0.1f, 0.2f, 0.8f, 11);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_tex);
    glViewport(0, 0, 16, 16);
    for (int z = 0; z < 4; ++z) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, tex3d, 0, z);
      pattern(16, z, 0.2f * static_cast<float>(z + 1), 0.7f, 0.3f);
    }
    for (int k = 0; k < 12; ++k) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, cubes, 0, k);
      pattern(16, k, 0.07f * static_cast<float>(k + 1), 0.2f, 0.9f - 0.05f * static_cast<float>(k));
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    for (int level = 0; level < 2; ++level) {
      glNamedFramebufferTexture(fb_tex, GL_COLOR_ATTACHMENT0, dsa, level);
      glBindFramebuffer(GL_FRAMEBUFFER, fb_tex);
      glViewport(0, 0, 32 >> level, 32 >> level);
      pattern(32 >> level, level + 2, level ? 0.9f : 0.1f, 0.4f, level ? 0.1f : 0.8f);
      ringAt(0, 0, 0.5f, level);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
  }
  // Blits (x0, y0, x1, y1) of the bound read framebuffer onto the window at (dx, dy).
  static void toWindow(GLuint read_fb, int w, int h, int dx, int dy, int dw, int dh) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_fb);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, w, h, dx, dy, dx + dw, dy + dh, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  void frame(int f) {
    if (f == 0) drawOnce();
    clear(f);
    // Through the frame-0 depth: a ring over everything, kept only where nothing was nearer.
    glBindFramebuffer(GL_FRAMEBUFFER, fb_depth);
    glViewport(0, 0, 32, 32);
    glClearColor(0.05f * static_cast<float>(f % 10), 0.1f, 0.1f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_FALSE);
    glUseProgram(prog);
    ringAt(0, 0, 2.0f, f);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_stencil);  // and where the frame-0 stencil is 0
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 0, 0xFF);
    ringAt(0.1f, 0, 2.0f, f + 4);
    glStencilFunc(GL_ALWAYS, 0, 0xFF);
    glDisable(GL_STENCIL_TEST);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    glViewport(0, 0, kSize, kSize);
    toWindow(fb_depth, 32, 32, 0, 0, 32, 32);
    toWindow(fb_draw, 16, 32, 32, 0, 16, 32);  // the left half
    toWindow(fb_10, 16, 16, 48, 0, 16, 16);
    toWindow(fb_11f, 16, 16, 48, 16, 16, 16);
    toWindow(fb_ms, 16, 32, 0, 32, 16, 32);  // resolves every frame
    toWindow(fb_mstex, 16, 32, 16, 32, 16, 32);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_tex);
    glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, tex3d, 0, f % 4);
    toWindow(fb_tex, 16, 16, 32, 32, 16, 16);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_tex);
    glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, cubes, 0, (f * 5) % 12);
    toWindow(fb_tex, 16, 16, 48, 32, 16, 16);
    glNamedFramebufferTexture(fb_tex, GL_COLOR_ATTACHMENT0, dsa, 1);
    toWindow(fb_tex, 16, 16, 32, 48, 16, 16);
    toWindow(fb_stencil, 32, 32, 48, 48, 16, 16);  // the depth and stencil pass, halved
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
};

// GL 4.5 direct state access: buffers, vertex arrays and textures created and filled without
// binding them (glCreate*, glNamedBuffer*, glVertexArray*, glTexture*, glBindTextureUnit).
struct Dsa {
  GLuint prog = 0, vao = 0, vbo = 0, tex = 0;
  GLint off = -1;
  void setup() {
    prog = program(kTexVs, kTexFs);
    off = glGetUniformLocation(prog, "offset");
    static const float q[] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glCreateBuffers(1, &vbo);
    glNamedBufferStorage(vbo, sizeof q, q, GL_DYNAMIC_STORAGE_BIT);
    glCreateVertexArrays(1, &vao);
    glVertexArrayVertexBuffer(vao, 0, vbo, 0, 2 * sizeof(float));
    glVertexArrayAttribFormat(vao, 0, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, 0, 0);
    glEnableVertexArrayAttrib(vao, 0);
    glCreateTextures(GL_TEXTURE_2D, 1, &tex);
    glTextureStorage2D(tex, 1, GL_RGBA8, 16, 16);
    glTextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    auto p = picture(16, 16, f, 3);
    glTextureSubImage2D(tex, 0, 0, 0, 16, 16, GL_RGBA, GL_UNSIGNED_BYTE, p.data());
    float q[] = {-1, -1, 1, -1, -1, 1, 1, 1.0f - 0.02f * static_cast<float>(f % 30)};
    glNamedBufferSubData(vbo, 0, sizeof q, q);
    glBindTextureUnit(0, tex);
    glBindVertexArray(vao);
    glUniform2f(off, 0.2f * static_cast<float>(f % 5) - 0.4f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// glReadPixels in the middle of a frame: what the program read back decides what it draws
// next (the clear colour of a scissored corner), so the replay is right only if the stream
// carries the values the master read.
struct ReadPixels {
  GLuint prog = 0;
  GLint off = -1;
  void setup() {
    prog = program(kVs, kFs);
    off = glGetUniformLocation(prog, "offset");
  }
  void frame(int f) {
    clear(f);
    glUseProgram(prog);
    auto v = ring(16, 0, 0, 0.5f, f);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    attribs(v.data());
    glUniform2f(off, 0, 0);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(v.size()));
    GLubyte px[4] = {0, 0, 0, 0};
    glReadPixels(kSize / 2 + 5, kSize / 2 + 3, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, 0, 16, 16);
    glClearColor(px[1] / 255.0f, px[2] / 255.0f, px[0] / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
  }
};

// Fixed-function client arrays (glVertexPointer, glColorPointer, glTexCoordPointer through
// glClientActiveTexture unit 1) with glDrawElements from client indices.
struct FixedArrays {
  GLuint tex = 0;
  void setup() {
    glGenTextures(1, &tex);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    auto p = picture(8, 8, 0, 5);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 8, 8, 0, GL_RGBA, GL_UNSIGNED_BYTE, p.data());
    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glActiveTexture(GL_TEXTURE0);
  }
  void frame(int f) {
    clear(f);
    float xy[] = {-0.8f, -0.8f, 0.8f, -0.8f,
                  -0.8f, 0.8f,  0.8f, 0.8f - 0.02f * static_cast<float>(f % 40)};
    GLubyte rgba[] = {
        255, 0,   0,  255, 0, 255, 0, 255, 0, 0, 255, 255, static_cast<GLubyte>(f * 9 & 255),
        255, 255, 255};
    float st[] = {0, 0, 1, 0, 0, 1, 1, 1};
    GLubyte idx[] = {0, 1, 2, 1, 3, 2};
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(2, GL_FLOAT, 0, xy);
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba);
    glClientActiveTexture(GL_TEXTURE1);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(2, GL_FLOAT, 0, st);
    glClientActiveTexture(GL_TEXTURE0);
    glDrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_BYTE, idx);
  }
};

// Two contexts sharing objects: context 2 (created sharing context 1's objects) makes the
// texture and uploads it every frame; context 1 draws with it.
struct SharedContexts {
  GLuint prog = 0, vao = 0, tex = 0;
  GLint off = -1;
  void setup() {
    glXMakeCurrent(g_dpy, g_win, g_ctx2);
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 8, 8, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glXMakeCurrent(g_dpy, g_win, g_ctx);
    prog = program(kTexVs, kTexFs);
    off = glGetUniformLocation(prog, "offset");
    vao = quadVao();
  }
  void frame(int f) {
    glXMakeCurrent(g_dpy, g_win, g_ctx2);
    auto p = picture(8, 8, f, 7);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 8, 8, GL_RGBA, GL_UNSIGNED_BYTE, p.data());
    glFinish();
    glXMakeCurrent(g_dpy, g_win, g_ctx);
    clear(f);
    glUseProgram(prog);
    glBindVertexArray(vao);
    glBindTexture(GL_TEXTURE_2D, tex);
    glUniform2f(off, 0.01f * static_cast<float>(f % 20), 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// Objects that come and go: every frame 4 new textures and 2 new buffers, those of 8 frames
// ago deleted (32 textures and 16 buffers alive), a shader program built anew every 100
// frames; each frame draws with the newest texture.
struct Churn {
  struct Slot {
    GLuint tex[4] = {};
    GLuint buf[2] = {};
  };
  Slot ring[8];
  GLuint prog = 0, vao = 0;
  GLint off = -1;
  void build() {
    if (prog) glDeleteProgram(prog);
    prog = program(kTexVs, kTexFs);
    off = glGetUniformLocation(prog, "offset");
    // Its shaders go with it (flagged now, freed with the program).
    GLuint sh[2] = {};
    GLsizei n = 0;
    glGetAttachedShaders(prog, 2, &n, sh);
    for (GLsizei i = 0; i < n; ++i) glDeleteShader(sh[i]);
  }
  void setup() {
    build();
    vao = quadVao();
  }
  void frame(int f) {
    if (f % 100 == 99) build();
    Slot& s = ring[f % 8];
    glDeleteTextures(4, s.tex);
    glDeleteBuffers(2, s.buf);
    glGenTextures(4, s.tex);
    for (int i = 0; i < 4; ++i) {
      auto p = picture(16, 16, f + i, 5);
      glBindTexture(GL_TEXTURE_2D, s.tex[i]);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 16, 16, 0, GL_RGBA, GL_UNSIGNED_BYTE, p.data());
    }
    glGenBuffers(2, s.buf);
    std::vector<float> junk(256, static_cast<float>(f));
    for (GLuint b : s.buf) {
      glBindBuffer(GL_COPY_WRITE_BUFFER, b);
      glBufferData(GL_COPY_WRITE_BUFFER, junk.size() * sizeof(float), junk.data(), GL_STATIC_DRAW);
    }
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    clear(f);
    glUseProgram(prog);
    glBindVertexArray(vao);
    glBindTexture(GL_TEXTURE_2D, s.tex[f % 4]);
    glUniform2f(off, 0.01f * static_cast<float>(f % 20), 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// Display lists whose calls set state later frames draw with (issue 9, late join): lists
// that translate, scale and switch the matrix mode, bind and enable a texture on unit 1 and
// make it active, call other lists, and a glListBase for glCallLists with UNSIGNED_BYTE and
// INT arrays, all called in the first three frames only; list `step` is called (inside a
// push) every frame and redefined in frame 2. A joiner must get the matrices, the binding
// and the active unit the calls left.
struct CallLists {
  GLuint tex = 0, base = 0;
  GLuint step = 0;
  void quad(float s) {
    glBegin(GL_TRIANGLE_STRIP);
    glMultiTexCoord2f(GL_TEXTURE1, 0, 0);
    glVertex2f(-s, -s);
    glMultiTexCoord2f(GL_TEXTURE1, 1, 0);
    glVertex2f(s, -s);
    glMultiTexCoord2f(GL_TEXTURE1, 0, 1);
    glVertex2f(-s, s);
    glMultiTexCoord2f(GL_TEXTURE1, 1, 1);
    glVertex2f(s, s);
    glEnd();
  }
  void setup() {
    glGenTextures(1, &tex);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    auto p = picture(8, 8, 0, 9);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 8, 8, 0, GL_RGBA, GL_UNSIGNED_BYTE, p.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    glActiveTexture(GL_TEXTURE0);
    base = glGenLists(6);
    glNewList(base, GL_COMPILE);  // +0: a translation
    glTranslatef(0.1f, 0.05f, 0);
    glEndList();
    glNewList(base + 1, GL_COMPILE);  // +1: unit 1's texture, left active
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, tex);
    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glEndList();
    glNewList(base + 2, GL_COMPILE);  // +2: the projection, a restored push, modelview again
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glScalef(0.8f, 0.9f, 1);
    glMatrixMode(GL_MODELVIEW);
    glPushMatrix();
    glTranslatef(5, 5, 0);  // undone by the pop
    glPopMatrix();
    glEndList();
    glNewList(base + 3, GL_COMPILE);  // +3: nested calls
    glCallList(base);
    glCallList(base);
    glRotatef(10, 0, 0, 1);
    glEndList();
    glNewList(base + 4, GL_COMPILE);  // +4: a new base for the rest of its glCallLists
    glListBase(base + 1);
    glEndList();
    step = base + 5;
    glNewList(step, GL_COMPILE);
    glTranslatef(-0.3f, 0, 0);
    glEndList();
  }
  void frame(int f) {
    clear(f);
    if (f == 0) {
      glListBase(base);
      const GLubyte ub[] = {1, 3};
      glCallLists(2, GL_UNSIGNED_BYTE, ub);
    } else if (f == 1) {
      const GLint in[] = {2, 4, 2};  // base + 2, then (base + 1) + 2 = base + 3
      glCallLists(3, GL_INT, in);
    } else if (f == 2) {
      glCallList(step);  // the old body, then a new one
      glNewList(step, GL_COMPILE);
      glTranslatef(0, -0.2f, 0);
      glScalef(0.5f, 0.5f, 1);
      glEndList();
    }
    // Unit 1 is active and its texture bound only through the calls of frame 0.
    glPushMatrix();
    glTranslatef(0.02f * static_cast<float>(f % 10), 0, 0);
    glColor4f(1, 1, 1, 1);
    quad(0.4f);
    glPopMatrix();
    glPushMatrix();
    glCallList(step);
    glColor4f(0.5f, 1, 0.5f, 1);
    quad(0.2f);
    glPopMatrix();
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: gl_features MODE [FRAMES]\n");
    return 2;
  }
  std::string mode = argv[1];
  int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "gl_features: FRAMES must be a positive number, not '%s'\n", argv[2]);
    return 2;
  }
  ClientArrays ca;
  Restart rs;
  MapRange mr;
  Persistent ps;
  Ubo ub;
  Instancing in;
  PboUnpack pb;
  TexArray ta;
  Dsa ds;
  ReadPixels rp;
  FixedArrays fa;
  SharedContexts sc;
  Churn ch;
  MultiDraw md;
  MultiDrawElements me;
  IndirectCount ic;
  IndirectClientMemory im;
  IndirectClientArrays ia;
  IndirectClientCommands icc;
  RenderTargets rt;
  RenderTargetsBlit rb;
  CallLists cl;
  struct Mode {
    const char* name;
    void (*setup)(void*);
    void (*frame)(void*, int);
    void* self;
  };
#define MODE(n, obj)                                                \
  Mode{n, [](void* s) { static_cast<decltype(obj)*>(s)->setup(); }, \
       [](void* s, int f) { static_cast<decltype(obj)*>(s)->frame(f); }, &obj}
  Mode modes[] = {MODE("client-arrays", ca),
                  MODE("restart", rs),
                  MODE("map-range", mr),
                  MODE("persistent", ps),
                  MODE("ubo", ub),
                  MODE("instancing", in),
                  MODE("pbo-unpack", pb),
                  MODE("tex-array", ta),
                  MODE("dsa", ds),
                  MODE("readpixels", rp),
                  MODE("fixed-arrays", fa),
                  MODE("shared-contexts", sc),
                  MODE("churn", ch),
                  MODE("multidraw", md),
                  MODE("multidraw-elements", me),
                  MODE("indirect-count", ic),
                  MODE("indirect-client-memory", im),
                  MODE("indirect-client-arrays", ia),
                  MODE("indirect-client-commands", icc),
                  MODE("render-targets", rt),
                  MODE("render-targets-blit", rb),
                  MODE("call-lists", cl)};
#undef MODE
  const Mode* m = nullptr;
  for (const Mode& x : modes)
    if (mode == x.name) m = &x;
  if (!m) {
    std::fprintf(stderr, "gl_features: unknown mode '%s'; modes:", mode.c_str());
    for (const Mode& x : modes) std::fprintf(stderr, " %s", x.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  openWindow(mode == "shared-contexts");
  m->setup(m->self);
  for (int f = 0; f < frames; ++f) {
    m->frame(m->self, f);
    // The program is error-free, so an error here was raised by the shim's own GL calls.
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "gl_features: GL error 0x%04X in frame %d of %s\n", e, f, m->name);
      return 1;
    }
    glXSwapBuffers(g_dpy, g_win);
  }
  glXMakeCurrent(g_dpy, None, nullptr);
  if (g_ctx2) glXDestroyContext(g_dpy, g_ctx2);
  glXDestroyContext(g_dpy, g_ctx);
  XDestroyWindow(g_dpy, g_win);
  XCloseDisplay(g_dpy);
  return 0;
}
