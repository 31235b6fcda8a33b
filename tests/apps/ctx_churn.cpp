// ctx_churn: makes and destroys GLX contexts one after another, as glmark2 does with a context
// per scene, and reports its own resident memory after each, so a test can see whether the
// process (here: the shim streaming it) grows with every context made and destroyed.
//   ctx_churn CONTEXTS [FRAMES_PER_CONTEXT (3)] [keep]
// Each context builds a GLSL program, a vertex buffer and a texture (of a size that changes from
// one context to the next), draws FRAMES frames with
// them (swapping each) and is destroyed; with `keep` the objects are left to the context's
// destruction instead of being deleted first. After context i it prints "ctx i rss KIB" (from
// /proc/self/statm) on stdout.
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "gl_shader.h"
#include "glx_window.h"

namespace {

const char* kVertex =
    "#version 120\n"
    "attribute vec2 position;\n"
    "uniform float turn;\n"
    "varying vec2 uv;\n"
    "void main() {\n"
    "  uv = position * 0.5 + 0.5;\n"
    "  gl_Position = vec4(position * cos(turn), 0.0, 1.0);\n"
    "}\n";
const char* kFragment =
    "#version 120\n"
    "uniform sampler2D tex;\n"
    "varying vec2 uv;\n"
    "void main() { gl_FragColor = texture2D(tex, uv); }\n";

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "ctx_churn: %s\n", what);
  std::exit(1);
}

long rssKib() {
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long size = 0, resident = 0;
  int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * 4 : -1;  // pages of 4 KiB
}

GLuint shader(GLenum type, const char* src) {
  return gl_app::shader("ctx_churn", type, src);
}

long parse(const char* s, const char* what) {
  char* end = nullptr;
  long v = std::strtol(s, &end, 10);
  if (!*s || *end || v < 1 || v > 1000000) {
    std::fprintf(stderr, "ctx_churn: %s must be a number from 1 to 1000000, not '%s'\n", what, s);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4 || (argc == 4 && std::strcmp(argv[3], "keep") != 0)) {
    std::fprintf(stderr, "usage: ctx_churn CONTEXTS [FRAMES_PER_CONTEXT] [keep]\n");
    return 2;
  }
  const long contexts = parse(argv[1], "CONTEXTS");
  const long frames = argc >= 3 ? parse(argv[2], "FRAMES_PER_CONTEXT") : 3;
  const bool keep = argc == 4;
  glx_window::Opened w = glx_window::open("ctx_churn", 64, false, false);

  // Texels for the largest texture (512 x 512, glmark2's size); context c uploads a side of
  // 64 << (c % 4), so the uploads (16 KiB to 1 MiB, as glmark2's scenes' textures and meshes)
  // vary in size.
  std::vector<unsigned char> texels(size_t{512} * 512 * 4);
  for (size_t i = 0; i < texels.size(); ++i)
    texels[i] = (i & 3) == 3 ? 255 : static_cast<unsigned char>((i * 7) >> 2);
  const float quad[] = {-1, -1, 1, -1, -1, 1, 1, 1};

  for (long c = 1; c <= contexts; ++c) {
    GLXContext ctx = glXCreateNewContext(w.dpy, w.cfg, GLX_RGBA_TYPE, nullptr, True);
    if (!ctx) die("glXCreateNewContext failed");
    if (!glXMakeCurrent(w.dpy, w.win, ctx)) die("glXMakeCurrent failed");

    GLuint vs = shader(GL_VERTEX_SHADER, kVertex), fs = shader(GL_FRAGMENT_SHADER, kFragment);
    GLuint prog = glCreateProgram();
    glAttachShader(prog, vs);
    glAttachShader(prog, fs);
    glBindAttribLocation(prog, 0, "position");
    glLinkProgram(prog);
    GLint linked = 0;
    glGetProgramiv(prog, GL_LINK_STATUS, &linked);
    if (!linked) die("the program did not link");
    GLuint buf = 0, tex = 0;
    glGenBuffers(1, &buf);
    glBindBuffer(GL_ARRAY_BUFFER, buf);
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    const GLsizei side = 64 << (c % 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, side, side, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 texels.data());
    glUseProgram(prog);
    glUniform1i(glGetUniformLocation(prog, "tex"), 0);
    GLint turn = glGetUniformLocation(prog, "turn");
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glViewport(0, 0, 64, 64);

    for (long f = 0; f < frames; ++f) {
      glClearColor(0.1f, 0.2f, static_cast<float>(c % 10) / 10.0f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      glUniform1f(turn, static_cast<float>(f) * 0.1f);
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
      glXSwapBuffers(w.dpy, w.win);
    }

    if (!keep) {
      glDisableVertexAttribArray(0);
      glUseProgram(0);
      glDeleteTextures(1, &tex);
      glDeleteBuffers(1, &buf);
      glDeleteProgram(prog);
      glDeleteShader(vs);
      glDeleteShader(fs);
    }
    glXMakeCurrent(w.dpy, None, nullptr);
    glXDestroyContext(w.dpy, ctx);
    std::printf("ctx %ld rss %ld\n", c, rssKib());
    std::fflush(stdout);
  }
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
  return 0;
}
