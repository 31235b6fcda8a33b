// glx_window.h: the window the project's GLX test programs (tests/apps, tests/e2e) draw into:
// a double-buffered RGBA8 frame-buffer config on $DISPLAY and a mapped size x size window of its
// visual. Each program makes its own contexts on the config.
#pragma once

#include <GL/glx.h>
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>

namespace glx_window {

struct Opened {
  Display* dpy = nullptr;
  Window win = 0;
  GLXFBConfig cfg = nullptr;
};

// `depth`: the config has a 24-bit depth buffer; `pbuffers`: it can also make pbuffers. A missing
// display or config ends the program with "PROGRAM: reason" and status 1.
inline Opened open(const char* program, int size, bool depth, bool pbuffers) {
  auto die = [program](const char* what) {
    std::fprintf(stderr, "%s: %s\n", program, what);
    std::exit(1);
  };
  Opened o;
  o.dpy = XOpenDisplay(nullptr);
  if (!o.dpy) die("cannot open the X display");
  int attrs[] = {GLX_RENDER_TYPE,
                 GLX_RGBA_BIT,
                 GLX_DRAWABLE_TYPE,
                 GLX_WINDOW_BIT | (pbuffers ? GLX_PBUFFER_BIT : 0),
                 GLX_DOUBLEBUFFER,
                 True,
                 GLX_RED_SIZE,
                 8,
                 GLX_GREEN_SIZE,
                 8,
                 GLX_BLUE_SIZE,
                 8,
                 GLX_ALPHA_SIZE,
                 8,
                 depth ? GLX_DEPTH_SIZE : int(None),
                 24,
                 None};
  int n = 0;
  GLXFBConfig* cfgs = glXChooseFBConfig(o.dpy, DefaultScreen(o.dpy), attrs, &n);
  if (!cfgs || n == 0)
    die(pbuffers ? "no RGBA8 double-buffered GLX config with pbuffers"
                 : "no RGBA8 double-buffered GLX config");
  o.cfg = cfgs[0];
  XFree(cfgs);
  XVisualInfo* vi = glXGetVisualFromFBConfig(o.dpy, o.cfg);
  if (!vi) die("the GLX config has no X visual");
  XSetWindowAttributes swa{};
  swa.colormap = XCreateColormap(o.dpy, RootWindow(o.dpy, vi->screen), vi->visual, AllocNone);
  o.win = XCreateWindow(o.dpy, RootWindow(o.dpy, vi->screen), 0, 0, size, size, 0, vi->depth,
                        InputOutput, vi->visual, CWColormap, &swa);
  XFree(vi);
  XMapWindow(o.dpy, o.win);
  return o;
}

// A new (compatibility) context on the window's config, unshared, made current on the window;
// failing ends the program with "PROGRAM: cannot create a GL context" and status 1.
inline GLXContext makeCurrent(const char* program, const Opened& o) {
  GLXContext ctx = glXCreateNewContext(o.dpy, o.cfg, GLX_RGBA_TYPE, nullptr, True);
  if (!ctx) {
    std::fprintf(stderr, "%s: cannot create a GL context\n", program);
    std::exit(1);
  }
  glXMakeCurrent(o.dpy, o.win, ctx);
  return ctx;
}

}  // namespace glx_window
