/* cave_lines: a fixed-function GLX program that draws white lines at known places of its
 * eye space, for the CAVE seam test. Its camera sits at the origin looking down -z with a
 * glFrustum projection; with world origin 0 and scale 1 its eye space is the CAVE's tracker
 * space, so every line has a known position relative to the walls:
 *   - a horizontal line at y = 1 beyond the front-left corner (it crosses the front/left seam),
 *   - a vertical line at x = 0.3, z = -2.5 reaching below the floor (front/floor seam),
 *   - a red and green fan beyond the front wall turning 6 degrees per frame: the animation
 *     depends on the frame number only, so two runs give identical frames.
 * Usage: cave_lines [FRAMES]   (default 10; the shim's GLCAVE_MAX_FRAMES also ends it) */
#include <GL/gl.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
  int frames = argc > 1 ? atoi(argv[1]) : 10;
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "cave_lines: cannot open the X display\n");
    return 1;
  }
  int attrs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8,   GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE,
                 8,        GLX_DEPTH_SIZE,   16,           None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attrs);
  if (!vi) {
    fprintf(stderr, "cave_lines: no RGB double-buffered visual\n");
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.event_mask = StructureNotifyMask;
  Window win = XCreateWindow(dpy, root, 0, 0, 400, 400, 0, vi->depth, InputOutput, vi->visual,
                             CWColormap | CWEventMask, &swa);
  XMapWindow(dpy, win);
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  glXMakeCurrent(dpy, win, ctx);

  for (int f = 0; f < frames; ++f) {
    glViewport(0, 0, 400, 400);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glFrustum(-0.1, 0.1, -0.1, 0.1, 0.1, 100.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glLineWidth(3);
    glColor3f(1, 1, 1);
    glBegin(GL_LINES);
    glVertex3f(-4.0f, 1.0f, -0.5f); /* beyond the left wall ... */
    glVertex3f(0.5f, 1.0f, -4.0f);  /* ... to beyond the front wall */
    glVertex3f(0.3f, 1.0f, -2.5f);  /* beyond the front wall ... */
    glVertex3f(0.3f, -2.0f, -2.5f); /* ... to below the floor */
    glEnd();
    glPushMatrix();
    glTranslatef(-0.4f, 1.4f, -3.0f);
    glRotatef(6.0f * (float)f, 0, 0, 1);
    glBegin(GL_TRIANGLE_FAN);
    glColor3f(0.8f, 0.1f, 0.1f);
    glVertex3f(0, 0, 0);
    for (int k = 0; k <= 8; ++k) {
      float a = 0.785398f * (float)k;
      glColor3f(k % 2 ? 0.1f : 0.8f, k % 2 ? 0.7f : 0.1f, 0.1f);
      glVertex3f(0.5f * cosf(a), 0.5f * sinf(a), 0);
    }
    glEnd();
    glPopMatrix();
    glXSwapBuffers(dpy, win);
  }
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XCloseDisplay(dpy);
  return 0;
}
