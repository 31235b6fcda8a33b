// copy_image: glCopyImageSubData between textures and renderbuffers, for
// tests/e2e/copy_image.sh (docs/gl-stream.md, "Object names").
//
//   copy_image [FRAMES]
//
// Frame 0 generates three textures and two renderbuffers it deletes in frame 2 (so a slave
// that joins later makes fewer names, and its names for what follows differ from the
// master's), then a 32x32 pattern texture (uploaded), a texture the pattern is copied into in
// frame 0 only, a texture and a renderbuffer a renderbuffer is copied into every frame, and a
// texture a moving part of the pattern is copied into every frame. Every frame draws a
// frame-dependent square into the source renderbuffer (through a framebuffer), makes the three
// per-frame copies, and shows the four destinations in the window's quadrants: the textures
// drawn as textured quads, the destination renderbuffer blitted.
// 64x64 GLX window, compatibility context. Exit 0 after FRAMES swaps, 2 on a bad argument, 3
// when GL has no glCopyImageSubData (GL 4.3), 1 when glGetError reports an error.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "glx_window.h"

namespace {

constexpr int kSize = 64;
constexpr int kT = 32;  // the copied images' size

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "copy_image: %s\n", what);
  std::exit(1);
}

void check(const char* where, int f) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    std::fprintf(stderr, "copy_image: GL error 0x%04X %s in frame %d\n", e, where, f);
    std::exit(1);
  }
}

GLuint texture() {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  const std::vector<unsigned char> zeros(kT * kT * 4, 0);  // defined where nothing is copied
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kT, kT, 0, GL_RGBA, GL_UNSIGNED_BYTE, zeros.data());
  return t;
}

GLuint renderbuffer() {
  GLuint r = 0;
  glGenRenderbuffers(1, &r);
  glBindRenderbuffer(GL_RENDERBUFFER, r);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kT, kT);
  return r;
}

// Texture t on the window quadrant (qx, qy) (0 or 1 each; 0, 0 bottom left).
void show(GLuint t, int qx, int qy) {
  const float x0 = qx ? 0.0f : -1.0f, y0 = qy ? 0.0f : -1.0f;
  glBindTexture(GL_TEXTURE_2D, t);
  glBegin(GL_QUADS);
  glTexCoord2f(0, 0);
  glVertex2f(x0, y0);
  glTexCoord2f(1, 0);
  glVertex2f(x0 + 1, y0);
  glTexCoord2f(1, 1);
  glVertex2f(x0 + 1, y0 + 1);
  glTexCoord2f(0, 1);
  glVertex2f(x0, y0 + 1);
  glEnd();
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 30;
  if (frames <= 0) {
    std::fprintf(stderr, "copy_image: FRAMES must be a positive number, not '%s'\n", argv[1]);
    return 2;
  }
  const glx_window::Opened w = glx_window::open("copy_image", kSize, false, false);
  GLXContext ctx = glx_window::makeCurrent("copy_image", w);
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (!version || std::atof(version) < 4.3) {
    std::fprintf(stderr, "copy_image: GL %s has no glCopyImageSubData\n", version ? version : "?");
    return 3;
  }
  glViewport(0, 0, kSize, kSize);

  // Names the program deletes again (frame 2): a slave joining later never makes them.
  GLuint junk_tex[3], junk_rb[2];
  for (GLuint& t : junk_tex) glGenTextures(1, &t);
  for (GLuint& r : junk_rb) glGenRenderbuffers(1, &r);
  for (GLuint t : junk_tex) glBindTexture(GL_TEXTURE_2D, t);  // (glGen* alone makes no object)
  for (GLuint r : junk_rb) glBindRenderbuffer(GL_RENDERBUFFER, r);

  const GLuint pattern = texture();
  std::vector<unsigned char> px(kT * kT * 4);
  for (int y = 0; y < kT; ++y)
    for (int x = 0; x < kT; ++x) {
      unsigned char* p = &px[static_cast<size_t>((y * kT + x) * 4)];
      p[0] = static_cast<unsigned char>(x * 8);
      p[1] = static_cast<unsigned char>(y * 8);
      p[2] = ((x / 4 + y / 4) % 2) ? 255 : 40;
      p[3] = 255;
    }
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, kT, kT, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  const GLuint once = texture();     // the pattern copied in frame 0 only
  const GLuint from_rb = texture();  // the renderbuffer copied every frame
  const GLuint moving = texture();   // a moving part of the pattern, every frame
  const GLuint rb_src = renderbuffer(), rb_dst = renderbuffer();
  GLuint fb[2];
  glGenFramebuffers(2, fb);
  glBindFramebuffer(GL_FRAMEBUFFER, fb[0]);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_src);
  glBindFramebuffer(GL_FRAMEBUFFER, fb[1]);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_dst);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    die("the renderbuffer framebuffer is incomplete");
  glClearColor(0.0f, 0.0f, 0.3f, 1.0f);  // defined where nothing is copied
  glClear(GL_COLOR_BUFFER_BIT);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glCopyImageSubData(pattern, GL_TEXTURE_2D, 0, 0, 0, 0, once, GL_TEXTURE_2D, 0, 0, 0, 0, kT, kT,
                     1);
  check("setting up", 0);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();

  for (int f = 0; f < frames; ++f) {
    if (f == 2) {
      glDeleteTextures(3, junk_tex);
      glDeleteRenderbuffers(2, junk_rb);
    }
    // The source renderbuffer: a colour and a square that move with the frame.
    glBindFramebuffer(GL_FRAMEBUFFER, fb[0]);
    glViewport(0, 0, kT, kT);
    glDisable(GL_TEXTURE_2D);
    glClearColor(0.2f, static_cast<float>(f % 8) / 8.0f, 0.4f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    const float s = static_cast<float>(f % 10) / 10.0f - 0.8f;
    glColor3f(1.0f, 0.9f, 0.1f);
    glRectf(s, -0.5f, s + 0.6f, 0.3f);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, kSize, kSize);
    // The copies: renderbuffer to texture, renderbuffer to renderbuffer, texture to texture.
    glCopyImageSubData(rb_src, GL_RENDERBUFFER, 0, 0, 0, 0, from_rb, GL_TEXTURE_2D, 0, 0, 0, 0, kT,
                       kT, 1);
    glCopyImageSubData(rb_src, GL_RENDERBUFFER, 0, 0, 0, 0, rb_dst, GL_RENDERBUFFER, 0, kT / 4,
                       kT / 4, 0, kT / 2, kT / 2, 1);
    const int m = (f * 3) % (kT / 2);
    glCopyImageSubData(pattern, GL_TEXTURE_2D, 0, m, m / 2, 0, moving, GL_TEXTURE_2D, 0, 0, 0, 0,
                       kT / 2, kT / 2, 1);
    check("copying", f);
    glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_TEXTURE_2D);
    glColor3f(1.0f, 1.0f, 1.0f);
    show(once, 0, 1);
    show(from_rb, 1, 1);
    show(moving, 1, 0);
    glDisable(GL_TEXTURE_2D);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb[1]);
    glBlitFramebuffer(0, 0, kT, kT, 0, 0, kSize / 2, kSize / 2, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    check("drawing", f);
    glXSwapBuffers(w.dpy, w.win);
  }
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
  return 0;
}
