// screen_once: a window-sized offscreen image drawn once and shown every frame, for
// tests/e2e/screen_late.sh (docs/cave-config.md "Offscreen passes at the wall's resolution").
//
//   screen_once [FRAMES [MS_PER_FRAME]]
//
// Frame 0 allocates an RGBA8 texture of the window's size without pixels (a screen-sized
// image: a wall of another size allocates it at its own) and a framebuffer object of it, and
// draws a pattern into it at the window's viewport: a grey background, four scissored clears
// (red, green, blue, white rectangles) and a triangle with red, green and blue corners. Every
// frame (frame 0 included) then draws the texture onto the whole window as a quad (nearest
// filtering, identity matrices) and swaps; the texture is never drawn into again, so a wall
// that joins later has only the master's journal for its pixels. 128x128 GLX window,
// compatibility context, sleeps MS_PER_FRAME (default 40) after each swap. Exit 0 after FRAMES
// (default 60) swaps, 2 on a bad argument, 1 when GL reports an error or the framebuffer is
// incomplete.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "glx_window.h"

namespace {

constexpr int kSize = 128;

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "screen_once: %s\n", what);
  std::exit(1);
}

void check(const char* where, int f) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    std::fprintf(stderr, "screen_once: GL error 0x%04X %s in frame %d\n", e, where, f);
    std::exit(1);
  }
}

void clearRect(int x, int y, int w, int h, float r, float g, float b) {
  glScissor(x, y, w, h);
  glClearColor(r, g, b, 1);
  glClear(GL_COLOR_BUFFER_BIT);
}

// The pattern, into the bound framebuffer object, in the window's numbers.
void drawPattern() {
  glViewport(0, 0, kSize, kSize);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.25f, 0.25f, 0.25f, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glEnable(GL_SCISSOR_TEST);
  clearRect(8, 8, 40, 24, 1, 0, 0);
  clearRect(80, 8, 40, 40, 0, 1, 0);
  clearRect(8, 88, 24, 32, 0, 0, 1);
  clearRect(100, 100, 20, 20, 1, 1, 1);
  glDisable(GL_SCISSOR_TEST);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glBegin(GL_TRIANGLES);
  glColor3f(1, 0, 0);
  glVertex2f(-0.6f, -0.2f);
  glColor3f(0, 1, 0);
  glVertex2f(0.5f, -0.1f);
  glColor3f(0, 0, 1);
  glVertex2f(0.0f, 0.7f);
  glEnd();
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 60;
  const int ms = argc > 2 ? std::atoi(argv[2]) : 40;
  if (frames <= 0 || ms < 0) {
    std::fprintf(stderr, "screen_once: FRAMES must be positive and MS_PER_FRAME not negative\n");
    return 2;
  }
  const glx_window::Opened w = glx_window::open("screen_once", kSize, false, false);
  GLXContext ctx = glx_window::makeCurrent("screen_once", w);
  GLuint tex = 0, fb = 0;
  for (int f = 0; f < frames; ++f) {
    if (f == 0) {
      glGenTextures(1, &tex);
      glBindTexture(GL_TEXTURE_2D, tex);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kSize, kSize, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glGenFramebuffers(1, &fb);
      glBindFramebuffer(GL_FRAMEBUFFER, fb);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        die("the framebuffer object is incomplete");
      drawPattern();
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      check("drawing the pattern", f);
    }
    glViewport(0, 0, kSize, kSize);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex);
    glColor3f(1, 1, 1);
    glBegin(GL_QUADS);
    glTexCoord2f(0, 0);
    glVertex2f(-1, -1);
    glTexCoord2f(1, 0);
    glVertex2f(1, -1);
    glTexCoord2f(1, 1);
    glVertex2f(1, 1);
    glTexCoord2f(0, 1);
    glVertex2f(-1, 1);
    glEnd();
    glDisable(GL_TEXTURE_2D);
    check("showing the texture", f);
    glXSwapBuffers(w.dpy, w.win);
    if (ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  }
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XDestroyWindow(w.dpy, w.win);
  XCloseDisplay(w.dpy);
  return 0;
}
