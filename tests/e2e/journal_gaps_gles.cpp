// journal_gaps_gles: a GLES 3.2 program whose render targets a late joiner could not rebuild
// before issue 9's GLES gap was closed (the shim read back 2D RGBA8 textures only):
// tests/e2e/late_join_targets.sh runs it under the shim and joins a slave late.
//
//   journal_gaps_gles gles-targets [FRAMES]
//     before frame 0: one framebuffer's RG8, RGBA16F (defined by glTexImage2D with FLOAT
//     data) and R11F_G11F_B10F textures and DEPTH24_STENCIL8 texture, and another's RGBA8
//     and DEPTH24_STENCIL8 renderbuffers, drawn into once (a triangle with varying depth,
//     stencil 0x5A under it); every frame draws through each depth-stencil attachment into a
//     texture of its own (depth test against a depth that changes with the frame, stencil
//     EQUAL), blits the colour renderbuffer into a texture and shows all six on the window;
//     and a cube map's faces, both layers of a DEPTH_COMPONENT24 2D array and level 1 of a
//     2-level RGBA8 texture drawn once, shown every frame too.
//
// 64x64 EGL window. Exit 0 after FRAMES swaps, 2 on a bad argument, 1 when GLES lacks what
// it needs or glGetError reports an error.
#include <GLES3/gl32.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../apps/gles_window.h"

namespace {

constexpr const char* kName = "journal_gaps_gles";
constexpr int kT = 32;

GLuint program(const char* vs, const char* fs) {
  GLuint p = glCreateProgram();
  glAttachShader(p, gles_app::shader(kName, GL_VERTEX_SHADER, vs));
  glAttachShader(p, gles_app::shader(kName, GL_FRAGMENT_SHADER, fs));
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) gles_app::die(kName, "a program does not link");
  return p;
}

GLuint texture(GLenum ifmt) {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexStorage2D(GL_TEXTURE_2D, 1, ifmt, kT, kT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

void complete(const char* what) {
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    gles_app::die(kName, std::string(what) + " is not complete");
}

struct GlesTargets {
  GLuint rg8 = 0, half = 0, r11 = 0, ds_tex = 0, col_rb = 0, ds_rb = 0;
  GLuint through_tex = 0, through_rb = 0, blitted = 0;
  GLuint fb_tex = 0, fb_rb = 0, fb_through_tex = 0, fb_through_rb = 0, fb_blit = 0;
  GLuint cube = 0, depth_array = 0, mips = 0;
  GLuint fill = 0, show = 0, vao = 0;
  GLint fill_z = -1, fill_k = -1, show_shift = -1;
  void setup() {
    // A triangle strip over the whole target from gl_VertexID, its depth from z + x / 2.
    const char* vs =
        "#version 300 es\n"
        "uniform float z; out vec2 uv;\n"
        "void main() { vec2 p = vec2(gl_VertexID & 1, gl_VertexID >> 1);\n"
        "  uv = p; gl_Position = vec4(p * 2.0 - 1.0, z + p.x * 0.5, 1.0); }\n";
    const char* fill_fs =
        "#version 300 es\n"
        "precision highp float; in vec2 uv; uniform float k;\n"
        "layout(location = 0) out vec4 o0; layout(location = 1) out vec4 o1;\n"
        "layout(location = 2) out vec4 o2;\n"
        "void main() { o0 = vec4(uv.x, k, 1.0 - uv.y * k, 1.0);\n"
        "  o1 = vec4(uv * 3.5 - 1.0, k * 7.25, 0.5); o2 = vec4(uv.yx * 5.0, k + 0.125, 1.0); }\n";
    const char* show_fs =
        "#version 300 es\n"
        "precision highp float; in vec2 uv; out vec4 o; uniform vec2 shift;\n"
        "uniform sampler2D t0, t1, t2, t3, t4, t5, t8; uniform samplerCube t6;\n"
        "uniform highp sampler2DArray t7;\n"
        "void main() { vec2 q = fract(uv + shift); ivec2 p = ivec2(q * 32.0);\n"
        "  int band = int(q.y * 9.0);\n"
        "  vec4 c = band == 0 ? texelFetch(t0, p, 0) : band == 1 ? texelFetch(t1, p, 0)\n"
        "    : band == 2 ? texelFetch(t2, p, 0) : band == 3 ? texelFetch(t3, p, 0)\n"
        "    : band == 4 ? texelFetch(t4, p, 0) : band == 5 ? texelFetch(t5, p, 0)\n"
        "    : band == 6 ? texture(t6, vec3(q * 2.0 - 1.0, q.x > 0.5 ? 1.0 : -1.0).zxy)\n"
        "    : band == 7 ? vec4(texelFetch(t7, ivec3(p, p.x & 1), 0).r)\n"
        "    : texelFetch(t8, p / 2, 1);\n"
        "  o = vec4(fract(abs(c.rgb)), 1.0); }\n";
    fill = program(vs, fill_fs);
    fill_z = glGetUniformLocation(fill, "z");
    fill_k = glGetUniformLocation(fill, "k");
    show = program(vs, show_fs);
    show_shift = glGetUniformLocation(show, "shift");
    glUseProgram(show);
    const char* names[] = {"t0", "t1", "t2", "t3", "t4", "t5", "t6", "t7", "t8"};
    for (int i = 0; i < 9; ++i) glUniform1i(glGetUniformLocation(show, names[i]), i);
    glUniform1f(glGetUniformLocation(show, "z"), 0.0f);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    rg8 = texture(GL_RG8);
    r11 = texture(GL_R11F_G11F_B10F);
    ds_tex = texture(GL_DEPTH24_STENCIL8);
    through_tex = texture(GL_RGBA8);
    through_rb = texture(GL_RGBA8);
    blitted = texture(GL_RGBA8);
    glGenTextures(1, &half);  // RGBA16F from FLOAT data: read back as HALF_FLOAT
    glBindTexture(GL_TEXTURE_2D, half);
    std::vector<float> grey(kT * kT * 4, 0.25f);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, kT, kT, 0, GL_RGBA, GL_FLOAT, grey.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    GLuint rbs[2];
    glGenRenderbuffers(2, rbs);
    col_rb = rbs[0];
    ds_rb = rbs[1];
    glBindRenderbuffer(GL_RENDERBUFFER, col_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kT, kT);
    glBindRenderbuffer(GL_RENDERBUFFER, ds_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, kT, kT);
    GLuint fbs[5];
    glGenFramebuffers(5, fbs);
    fb_tex = fbs[0];
    fb_rb = fbs[1];
    fb_through_tex = fbs[2];
    fb_through_rb = fbs[3];
    fb_blit = fbs[4];
    glBindFramebuffer(GL_FRAMEBUFFER, fb_tex);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, rg8, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, half, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, r11, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, ds_tex, 0);
    const GLenum three[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, three);
    complete("the texture framebuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, col_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ds_rb);
    complete("the renderbuffer framebuffer");
    // Drawn once: cleared (depth 1, stencil 3), then a triangle with depth varying across x
    // writing stencil 0x5A.
    glViewport(0, 0, kT, kT);
    glUseProgram(fill);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0x5A, 0xFF);
    glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
    const GLuint targets[] = {fb_tex, fb_rb};
    for (int i = 0; i < 2; ++i) {
      glBindFramebuffer(GL_FRAMEBUFFER, targets[i]);
      glClearColor(0.1f, 0.6f * static_cast<float>(i), 0.3f, 1);
      glClearDepthf(1);
      glClearStencil(3);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
      glUniform1f(fill_z, -0.4f + 0.2f * static_cast<float>(i));
      glUniform1f(fill_k, 0.3f + 0.4f * static_cast<float>(i));
      glDrawArrays(GL_TRIANGLES, i, 3);
    }
    // The framebuffers drawing through those depth-stencil attachments, and the blit target.
    glBindFramebuffer(GL_FRAMEBUFFER, fb_through_tex);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, through_tex, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, ds_tex, 0);
    complete("the framebuffer through the depth-stencil texture");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_through_rb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, through_rb, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ds_rb);
    complete("the framebuffer through the depth-stencil renderbuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_blit);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, blitted, 0);
    complete("the blit framebuffer");
    glDisable(GL_STENCIL_TEST);
    // A cube map's six faces, a depth 2D array's two layers and a texture's level 1.
    GLuint more[3];
    glGenTextures(3, more);
    cube = more[0];
    depth_array = more[1];
    mips = more[2];
    glBindTexture(GL_TEXTURE_CUBE_MAP, cube);
    glTexStorage2D(GL_TEXTURE_CUBE_MAP, 1, GL_RGBA8, kT, kT);
    glBindTexture(GL_TEXTURE_2D_ARRAY, depth_array);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_DEPTH_COMPONENT24, kT, kT, 2);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, mips);
    glTexStorage2D(GL_TEXTURE_2D, 2, GL_RGBA8, kT, kT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    GLuint fb_more = 0;
    glGenFramebuffers(1, &fb_more);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_more);
    const GLenum one[] = {GL_COLOR_ATTACHMENT0};
    glDrawBuffers(1, one);
    for (int face = 0; face < 6; ++face) {
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                             GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(face), cube, 0);
      complete("the cube-map framebuffer");
      glClearColor(0.15f * static_cast<float>(face), 0.5f, 0.2f, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glUniform1f(fill_k, 0.1f * static_cast<float>(face + 1));
      glDrawArrays(GL_TRIANGLES, face & 1, 3);
    }
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mips, 1);
    complete("the level-1 framebuffer");
    glViewport(0, 0, kT / 2, kT / 2);
    glClearColor(0.7f, 0.2f, 0.5f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUniform1f(fill_k, 0.6f);
    glDrawArrays(GL_TRIANGLES, 1, 3);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, 0, 0);
    glViewport(0, 0, kT, kT);
    glDepthFunc(GL_ALWAYS);
    for (int layer = 0; layer < 2; ++layer) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, depth_array, 0, layer);
      complete("the depth array framebuffer");
      glClearDepthf(0.25f + 0.5f * static_cast<float>(layer));
      glClear(GL_DEPTH_BUFFER_BIT);
      glUniform1f(fill_z, -0.6f + 0.5f * static_cast<float>(layer));
      glDrawArrays(GL_TRIANGLES, layer, 3);
    }
    glDepthFunc(GL_LESS);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 0x5A, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glDepthMask(GL_FALSE);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, 64, 64);
  }
  void frame(int f) {
    glUseProgram(fill);
    glViewport(0, 0, kT, kT);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_STENCIL_TEST);
    const GLuint through[] = {fb_through_tex, fb_through_rb};
    for (int i = 0; i < 2; ++i) {
      glBindFramebuffer(GL_FRAMEBUFFER, through[i]);
      glClearColor(0.05f, 0.02f * static_cast<float>(f % 40), 0.3f, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glUniform1f(fill_z, -0.5f + 0.03f * static_cast<float>(f % 30));
      glUniform1f(fill_k, 0.02f * static_cast<float>((f + 9 * i) % 45));
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_STENCIL_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb_rb);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb_blit);
    glBlitFramebuffer(0, 0, kT, kT, 0, 0, kT, kT, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, 64, 64);
    glClearColor(0.2f, 0.1f, 0.02f * static_cast<float>(f % 30), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(show);
    glUniform2f(show_shift, 0.03f * static_cast<float>(f % 33), 0);
    const GLuint shown[] = {rg8, half, r11, through_tex, through_rb, blitted};
    for (int i = 0; i < 6; ++i) {
      glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
      glBindTexture(GL_TEXTURE_2D, shown[i]);
    }
    glActiveTexture(GL_TEXTURE6);
    glBindTexture(GL_TEXTURE_CUBE_MAP, cube);
    glActiveTexture(GL_TEXTURE7);
    glBindTexture(GL_TEXTURE_2D_ARRAY, depth_array);
    glActiveTexture(GL_TEXTURE8);
    glBindTexture(GL_TEXTURE_2D, mips);
    glActiveTexture(GL_TEXTURE0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "gles-targets") {
    std::fprintf(stderr, "usage: journal_gaps_gles gles-targets [FRAMES]\n");
    return 2;
  }
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "journal_gaps_gles: FRAMES must be a positive number, not '%s'\n",
                 argv[2]);
    return 2;
  }
  gles_app::Window w(kName, 3, 2);
  GlesTargets g;
  g.setup();
  for (int f = 0; f < frames; ++f) {
    g.frame(f);
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "journal_gaps_gles: GL error 0x%04X in frame %d\n", e, f);
      return 1;
    }
    w.swap();
  }
  return 0;
}
