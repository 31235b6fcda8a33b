// journal_gaps_gles: GLES programs whose render targets a late joiner could not rebuild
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
//   journal_gaps_gles gles-more-targets [FRAMES]: RGB8 and RGB textures, an RGB8
//     renderbuffer and multisampled renderbuffers (GlesMoreTargets below).
//   journal_gaps_gles gles2-mips [FRAMES]: a GLES 2.0 context, mip levels past 0 drawn into
//     (Gles2Mips below).
//
// 64x64 EGL window. Exit 0 after FRAMES swaps, 2 on a bad argument, 1 when GLES lacks what
// it needs or glGetError reports an error.
#include <GLES3/gl32.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// A triangle strip over the whole target from gl_VertexID, its depth from z + x / 2.
constexpr const char* kStripVs =
    "#version 300 es\n"
    "uniform float z; out vec2 uv;\n"
    "void main() { vec2 p = vec2(gl_VertexID & 1, gl_VertexID >> 1);\n"
    "  uv = p; gl_Position = vec4(p * 2.0 - 1.0, z + p.x * 0.5, 1.0); }\n";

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
    const char* vs = kStripVs;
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

// gles-more-targets: the GLES render targets the read-back left out before (issue 9, the
// "GLES limits"): colour ones whose transfer format is not GL's read format (an RGB8 texture
// from glTexStorage2D, an unsized RGB one from glTexImage2D, an RGB8 renderbuffer) and
// multisampled renderbuffers (4-sample RGBA8, RGBA16F, DEPTH24_STENCIL8, RGBA8UI and
// STENCIL_INDEX8) and a 4-sample RGBA8 texture (glTexStorage2DMultisample), all drawn into
// once. Every frame blits the RGB8 renderbuffer into a texture,
// resolves the colour ones into textures, draws through the depth-stencil one (depth test against a
// depth that changes with the frame, stencil EQUAL) and the stencil one into 4-sample colour
// renderbuffers resolved into textures, and shows them all. The depth and stencil drawn once are
// alike in every sample of a pixel (gl_FragDepth over a pixel-aligned rectangle), since the joiner
// gets one value a pixel.
struct GlesMoreTargets {
  GLuint rgb8 = 0, rgb = 0, rgb8_rb = 0, ms_col = 0, ms_half = 0, ms_ds = 0, ms_through = 0,
         ms_ui = 0, ms_st = 0, ms_st_col = 0, ms_tex = 0;
  GLuint shown_rb = 0, shown_col = 0, shown_half = 0, shown_through = 0, shown_ui = 0, shown_st = 0,
         shown_tex = 0;
  GLuint fb_rb = 0, fb_ms = 0, fb_through = 0, fb_ui = 0, fb_out = 0, fb_st = 0, fb_tex_ms = 0;
  GLuint fill = 0, fill_ui = 0, depth = 0, show = 0, vao = 0;
  GLint fill_z = -1, fill_k = -1, show_shift = -1;
  static GLuint rb(GLsizei samples, GLenum ifmt) {
    GLuint r = 0;
    glGenRenderbuffers(1, &r);
    glBindRenderbuffer(GL_RENDERBUFFER, r);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, ifmt, kT, kT);
    return r;
  }
  void setup() {
    const char* vs = kStripVs;
    const char* fill_fs =
        "#version 300 es\n"
        "precision highp float; in vec2 uv; uniform float k;\n"
        "layout(location = 0) out vec4 o0; layout(location = 1) out vec4 o1;\n"
        "void main() { o0 = vec4(uv.x, k, 1.0 - uv.y * k, 0.25 + uv.y * 0.5);\n"
        "  o1 = vec4(uv * 3.5 - 1.0, k * 7.25, 0.5); }\n";
    const char* fill_ui_fs =
        "#version 300 es\n"
        "precision highp float; in vec2 uv; uniform float k;\n"
        "layout(location = 0) out highp uvec4 o;\n"
        "void main() { o = uvec4(uv.x * 255.0, k * 200.0, uv.y * 97.0, 7); }\n";
    const char* depth_fs =
        "#version 300 es\n"
        "precision highp float;\n"
        "void main() { gl_FragDepth = fract(gl_FragCoord.x * 0.0371 + gl_FragCoord.y * 0.0213); "
        "}\n";
    const char* show_fs =
        "#version 300 es\n"
        "precision highp float; in vec2 uv; out vec4 o; uniform vec2 shift;\n"
        "uniform sampler2D t0, t1, t2, t3, t4, t5, t7, t8; uniform highp usampler2D t6;\n"
        "void main() { vec2 q = fract(uv + shift); ivec2 p = ivec2(q * 32.0);\n"
        "  int band = int(q.y * 9.0);\n"
        "  vec4 c = band == 0 ? texelFetch(t0, p, 0) : band == 1 ? texelFetch(t1, p, 0)\n"
        "    : band == 2 ? texelFetch(t2, p, 0) : band == 3 ? texelFetch(t3, p, 0)\n"
        "    : band == 4 ? texelFetch(t4, p, 0) : band == 5 ? texelFetch(t5, p, 0)\n"
        "    : band == 6 ? vec4(texelFetch(t6, p, 0)) / 255.0 : band == 7 ? texelFetch(t7, p, 0)\n"
        "    : texelFetch(t8, p, 0);\n"
        "  o = vec4(fract(abs(c.rgb)) * (band == 3 ? c.a : 1.0), 1.0); }\n";
    fill = program(vs, fill_fs);
    fill_z = glGetUniformLocation(fill, "z");
    fill_k = glGetUniformLocation(fill, "k");
    fill_ui = program(vs, fill_ui_fs);
    depth = program(vs, depth_fs);
    show = program(vs, show_fs);
    show_shift = glGetUniformLocation(show, "shift");
    glUseProgram(show);
    const char* names[] = {"t0", "t1", "t2", "t3", "t4", "t5", "t6", "t7", "t8"};
    for (int i = 0; i < 9; ++i) glUniform1i(glGetUniformLocation(show, names[i]), i);
    glUniform1f(glGetUniformLocation(show, "z"), 0.0f);
    glUseProgram(depth);
    glUniform1f(glGetUniformLocation(depth, "z"), 0.0f);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    rgb8 = texture(GL_RGB8);
    glGenTextures(1, &rgb);
    glBindTexture(GL_TEXTURE_2D, rgb);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, kT, kT, 0, GL_RGB, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    shown_rb = texture(GL_RGBA8);
    shown_col = texture(GL_RGBA8);
    shown_half = texture(GL_RGBA16F);
    shown_through = texture(GL_RGBA8);
    shown_ui = texture(GL_RGBA8UI);
    shown_st = texture(GL_RGBA8);
    shown_tex = texture(GL_RGBA8);
    glGenTextures(1, &ms_tex);  // a 2D multisample texture (GLES 3.1)
    glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, ms_tex);
    glTexStorage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, 4, GL_RGBA8, kT, kT, GL_TRUE);
    rgb8_rb = rb(0, GL_RGB8);
    ms_col = rb(4, GL_RGBA8);
    ms_half = rb(4, GL_RGBA16F);
    ms_ds = rb(4, GL_DEPTH24_STENCIL8);
    ms_through = rb(4, GL_RGBA8);
    ms_ui = rb(4, GL_RGBA8UI);
    ms_st = rb(4, GL_STENCIL_INDEX8);
    ms_st_col = rb(4, GL_RGBA8);
    GLuint fbs[8];
    glGenFramebuffers(8, fbs);
    fb_st = fbs[6];
    fb_tex_ms = fbs[7];
    GLuint fb_tex = fbs[0];
    fb_rb = fbs[1];
    fb_ms = fbs[2];
    fb_through = fbs[3];
    fb_ui = fbs[4];
    fb_out = fbs[5];
    const GLenum two[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glBindFramebuffer(GL_FRAMEBUFFER, fb_tex);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, rgb8, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, rgb, 0);
    glDrawBuffers(2, two);
    complete("the RGB texture framebuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rgb8_rb);
    complete("the RGB8 renderbuffer framebuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_ms);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_col);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, ms_half);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ms_ds);
    glDrawBuffers(2, two);
    complete("the multisampled framebuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_through);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_through);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ms_ds);
    complete("the framebuffer through the multisampled depth-stencil");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_ui);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_ui);
    complete("the multisampled integer framebuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_st);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_st_col);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ms_st);
    complete("the multisampled stencil framebuffer");
    glBindFramebuffer(GL_FRAMEBUFFER, fb_tex_ms);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE, ms_tex,
                           0);
    complete("the multisample texture framebuffer");
    // Drawn once: colour triangles over a clear (edges partly covering pixels: the joiner
    // gets their resolved colour); then depth and stencil on the left half, pixel-aligned.
    glViewport(0, 0, kT, kT);
    const GLuint colour_fbs[] = {fb_tex, fb_rb, fb_ms, fb_tex_ms};
    for (int i = 0; i < 4; ++i) {
      glBindFramebuffer(GL_FRAMEBUFFER, colour_fbs[i]);
      glClearColor(0.1f, 0.3f * static_cast<float>(i), 0.3f, 0.75f);
      glClearDepthf(1);
      glClearStencil(3);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
      glUseProgram(fill);
      glUniform1f(fill_z, 0);
      glUniform1f(fill_k, 0.3f + 0.2f * static_cast<float>(i));
      glDrawArrays(GL_TRIANGLES, i & 1, 3);
    }
    glViewport(0, 0, kT / 2, kT);
    glUseProgram(depth);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_ALWAYS);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0x5A, 0xFF);
    glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    // The stencil-only one: 0x33 in the lower half over a clear to 3.
    glBindFramebuffer(GL_FRAMEBUFFER, fb_st);
    glClearStencil(3);
    glClear(GL_STENCIL_BUFFER_BIT);
    glViewport(0, 0, kT, kT / 2);
    glStencilFunc(GL_ALWAYS, 0x33, 0xFF);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthFunc(GL_LESS);
    glDisable(GL_DEPTH_TEST);
    glStencilFunc(GL_EQUAL, 0x5A, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glDisable(GL_STENCIL_TEST);
    glViewport(0, 0, kT, kT);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_ui);
    const GLuint zero[] = {3, 40, 5, 9};
    glClearBufferuiv(GL_COLOR, 0, zero);
    glUseProgram(fill_ui);
    glUniform1f(glGetUniformLocation(fill_ui, "k"), 0.7f);
    glUniform1f(glGetUniformLocation(fill_ui, "z"), 0.0f);
    glDrawArrays(GL_TRIANGLES, 1, 3);
    glDepthMask(GL_FALSE);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, 64, 64);
  }
  void resolve(GLuint from, GLenum buffer, GLuint into) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, from);
    glReadBuffer(buffer);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb_out);
    glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, into, 0);
    glBlitFramebuffer(0, 0, kT, kT, 0, 0, kT, kT, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  void frame(int f) {
    glUseProgram(fill);
    glViewport(0, 0, kT, kT);
    glBindFramebuffer(GL_FRAMEBUFFER, fb_through);
    glClearColor(0.05f, 0.02f * static_cast<float>(f % 40), 0.3f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 0x5A, 0xFF);
    glUniform1f(fill_z, -0.5f + 0.03f * static_cast<float>(f % 30));
    glUniform1f(fill_k, 0.02f * static_cast<float>(f % 45));
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisable(GL_DEPTH_TEST);
    // Through the stencil-only one (the stencil reference it leaves is the one at a cut).
    glBindFramebuffer(GL_FRAMEBUFFER, fb_st);
    glClear(GL_COLOR_BUFFER_BIT);
    glStencilFunc(GL_EQUAL, 0x33, 0xFF);
    glUniform1f(fill_k, 0.03f * static_cast<float>(f % 31));
    glDrawArrays(GL_TRIANGLES, f & 1, 3);
    glDisable(GL_STENCIL_TEST);
    resolve(fb_rb, GL_COLOR_ATTACHMENT0, shown_rb);
    resolve(fb_ms, GL_COLOR_ATTACHMENT0, shown_col);
    resolve(fb_ms, GL_COLOR_ATTACHMENT1, shown_half);
    resolve(fb_through, GL_COLOR_ATTACHMENT0, shown_through);
    resolve(fb_ui, GL_COLOR_ATTACHMENT0, shown_ui);
    resolve(fb_st, GL_COLOR_ATTACHMENT0, shown_st);
    resolve(fb_tex_ms, GL_COLOR_ATTACHMENT0, shown_tex);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, 64, 64);
    glClearColor(0.2f, 0.1f, 0.02f * static_cast<float>(f % 30), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(show);
    glUniform2f(show_shift, 0.03f * static_cast<float>(f % 33), 0);
    const GLuint shown[] = {rgb8,          rgb,      shown_rb, shown_col, shown_half,
                            shown_through, shown_ui, shown_st, shown_tex};
    for (int i = 0; i < 9; ++i) {
      glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
      glBindTexture(GL_TEXTURE_2D, shown[i]);
    }
    glActiveTexture(GL_TEXTURE0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

// gles2-mips (GLES 2.0: Mesa told to be one, MESA_GLES_VERSION_OVERRIDE): an RGB texture
// (glTexImage2D, RGB/UNSIGNED_BYTE) with a mip chain from glGenerateMipmap, level 0 and
// level 1 drawn into once (GL_OES_fbo_render_mipmap), and an RGBA one's level 1; every frame
// draws them minified and not (level 1 and level 0) onto the window.
struct Gles2Mips {
  GLuint rgb = 0, rgba = 0, fill = 0, show = 0;
  GLint fill_k = -1, fill_pos = -1, show_pos = -1, show_shift = -1;
  void setup() {
    const char* vs =
        "attribute vec2 pos; varying vec2 uv;\n"
        "void main() { uv = pos * 0.5 + 0.5; gl_Position = vec4(pos, 0.0, 1.0); }\n";
    const char* fill_fs =
        "precision mediump float; varying vec2 uv; uniform float k;\n"
        "void main() { gl_FragColor = vec4(uv.x, k, 1.0 - uv.y * k, 1.0); }\n";
    const char* show_fs =
        "precision mediump float; varying vec2 uv; uniform vec2 shift; uniform sampler2D t;\n"
        "void main() { gl_FragColor = vec4(texture2D(t, fract(uv + shift)).rgb, 1.0); }\n";
    fill = program(vs, fill_fs);
    show = program(vs, show_fs);
    fill_k = glGetUniformLocation(fill, "k");
    fill_pos = glGetAttribLocation(fill, "pos");
    show_pos = glGetAttribLocation(show, "pos");
    show_shift = glGetUniformLocation(show, "shift");
    const GLenum formats[] = {GL_RGB, GL_RGBA};
    GLuint* names[] = {&rgb, &rgba};
    GLuint fb = 0;
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glUseProgram(fill);
    for (int i = 0; i < 2; ++i) {
      glGenTextures(1, names[i]);
      glBindTexture(GL_TEXTURE_2D, *names[i]);
      glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(formats[i]), kT, kT, 0, formats[i],
                   GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glGenerateMipmap(GL_TEXTURE_2D);
      for (int level = i; level < 2; ++level) {
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, *names[i],
                               level);
        complete("a mip level's framebuffer");
        glViewport(0, 0, kT >> level, kT >> level);
        glClearColor(0.1f + 0.4f * static_cast<float>(level), 0.3f, 0.2f * static_cast<float>(i),
                     1);
        glClear(GL_COLOR_BUFFER_BIT);
        glUniform1f(fill_k, 0.2f + 0.3f * static_cast<float>(level + i));
        quad(fill_pos, level == 0 ? 0.6f : -0.4f);
      }
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, 64, 64);
  }
  // A triangle (x0 tilts it) over part of the viewport.
  static void quad(GLint pos, float x0) {
    const float v[] = {-1, -1, x0, 1, 1, -0.5f, -1, -1, 1, -1, 1, 1, -1, 1};
    glVertexAttribPointer(static_cast<GLuint>(pos), 2, GL_FLOAT, GL_FALSE, 0, v);
    glEnableVertexAttribArray(static_cast<GLuint>(pos));
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  void frame(int f) {
    glClearColor(0.2f, 0.1f, 0.02f * static_cast<float>(f % 30), 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glUseProgram(show);
    glUniform2f(show_shift, 0.03f * static_cast<float>(f % 33), 0);
    // Each texture at 32x32 (level 0) and 16x16 (level 1), side by side.
    const GLuint textures[] = {rgb, rgba};
    const float all[] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glVertexAttribPointer(static_cast<GLuint>(show_pos), 2, GL_FLOAT, GL_FALSE, 0, all);
    glEnableVertexAttribArray(static_cast<GLuint>(show_pos));
    for (int i = 0; i < 2; ++i) {
      glBindTexture(GL_TEXTURE_2D, textures[i]);
      glViewport(32 * i, 0, 32, 32);
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
      glViewport(32 * i, 32, 16, 16);
      glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    glViewport(0, 0, 64, 64);
  }
};

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode != "gles-targets" && mode != "gles-more-targets" && mode != "gles2-mips") {
    std::fprintf(stderr,
                 "usage: journal_gaps_gles gles-targets|gles-more-targets|gles2-mips [FRAMES]\n");
    return 2;
  }
  const int frames = argc > 2 ? std::atoi(argv[2]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "journal_gaps_gles: FRAMES must be a positive number, not '%s'\n",
                 argv[2]);
    return 2;
  }
  // A GLES 2.0 context: Mesa gives 3.2 for a 2.0 request unless told otherwise.
  if (mode == "gles2-mips") setenv("MESA_GLES_VERSION_OVERRIDE", "2.0", 1);
  gles_app::Window w(kName, mode == "gles2-mips" ? 2 : 3, mode == "gles2-mips" ? 0 : 2);
  GlesTargets g;
  GlesMoreTargets more;
  Gles2Mips mips;
  if (mode == "gles2-mips") {
    const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    if (!version || std::strncmp(version, "OpenGL ES 2.", 12) != 0)
      gles_app::die(kName, std::string("not a GLES 2 context: ") + (version ? version : "none"));
    mips.setup();
  } else if (mode == "gles-more-targets") {
    more.setup();
  } else {
    g.setup();
  }
  for (int f = 0; f < frames; ++f) {
    if (mode == "gles2-mips")
      mips.frame(f);
    else if (mode == "gles-more-targets")
      more.frame(f);
    else
      g.frame(f);
    if (GLenum e = glGetError(); e != GL_NO_ERROR) {
      std::fprintf(stderr, "journal_gaps_gles: GL error 0x%04X in frame %d\n", e, f);
      return 1;
    }
    w.swap();
  }
  return 0;
}
