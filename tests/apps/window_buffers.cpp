// window_buffers: a GLX program that names its window's buffers, for the quad-buffer stereo
// test (tests/e2e/quad_buffer.sh): every frame it chooses GL_BACK to draw and read, draws a
// turning quad with a perspective camera (glFrustum, so a CAVE wall's eyes differ), blits the
// lower-left quarter of its window onto the upper-right one (read and drawn through GL_BACK),
// draws a white quad with GL_NONE as the draw buffer (it shows nowhere), names GL_BACK_RIGHT
// (an error on this mono window: the draw buffer stays GL_NONE, and a second white quad shows
// nowhere either), then draws a yellow triangle into glDrawBuffers(GL_BACK_LEFT).
// Usage: window_buffers [FRAMES]   (default 10; the shim's GLCAVE_MAX_FRAMES also ends it)
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdio>
#include <cstdlib>

#include "glx_window.h"

namespace {

constexpr int kSize = 128;

void whiteQuad() {
  glColor3f(1, 1, 1);
  glBegin(GL_QUADS);
  glVertex3f(-5, -5, -2);
  glVertex3f(5, -5, -2);
  glVertex3f(5, 5, -2);
  glVertex3f(-5, 5, -2);
  glEnd();
}

}  // namespace

int main(int argc, char** argv) {
  int frames = argc > 1 ? std::atoi(argv[1]) : 10;
  if (frames <= 0) {
    std::fprintf(stderr, "window_buffers: FRAMES must be a positive number\n");
    return 2;
  }
  glx_window::Opened w = glx_window::open("window_buffers", kSize, true, false);
  GLXContext ctx = glx_window::makeCurrent("window_buffers", w);
  for (int f = 0; f < frames; ++f) {
    glViewport(0, 0, kSize, kSize);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glFrustum(-0.1, 0.1, -0.1, 0.1, 0.1, 100.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDrawBuffer(GL_BACK);
    glReadBuffer(GL_BACK);
    glClearColor(0.1f, 0.1f, 0.2f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glPushMatrix();
    glTranslatef(0.1f, 1.3f, -3.0f);
    glRotatef(7.0f * static_cast<float>(f), 0, 0, 1);
    glBegin(GL_QUADS);
    glColor3f(0.9f, 0.2f, 0.1f);
    glVertex3f(-0.6f, -0.6f, 0);
    glColor3f(0.1f, 0.8f, 0.2f);
    glVertex3f(0.6f, -0.6f, 0);
    glColor3f(0.1f, 0.2f, 0.9f);
    glVertex3f(0.6f, 0.6f, 0);
    glColor3f(0.9f, 0.9f, 0.1f);
    glVertex3f(-0.6f, 0.6f, 0);
    glEnd();
    glPopMatrix();
    glDisable(GL_DEPTH_TEST);
    glBlitFramebuffer(0, 0, kSize / 2, kSize / 2, kSize / 2, kSize / 2, kSize, kSize,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glDrawBuffer(GL_NONE);
    whiteQuad();
    glDrawBuffer(GL_BACK_RIGHT);  // GL_INVALID_OPERATION here: still GL_NONE
    whiteQuad();
    const GLenum left = GL_BACK_LEFT;
    glDrawBuffers(1, &left);
    glColor3f(1, 1, 0);
    glBegin(GL_TRIANGLES);
    glVertex3f(-0.5f, 1.0f, -2.5f);
    glVertex3f(0.3f, 1.0f, -2.5f);
    glVertex3f(-0.1f, 1.6f, -2.5f);
    glEnd();
    while (glGetError() != GL_NO_ERROR) {
    }
    glXSwapBuffers(w.dpy, w.win);
  }
  glXMakeCurrent(w.dpy, None, nullptr);
  glXDestroyContext(w.dpy, ctx);
  XCloseDisplay(w.dpy);
  return 0;
}
