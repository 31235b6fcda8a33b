// A 64 x 64 (or size x size) X11 window with an EGL surface and a current OpenGL ES context, for
// the GLES test programs (gles2_client_arrays, gles31_indirect), and their shader helper. Header
// only: each program is one file, linked against EGL, GLES and X11.
#pragma once

#include <EGL/egl.h>
#include <GLES2/gl2.h>
#include <X11/Xlib.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "gl_shader.h"

namespace gles_app {

[[noreturn]] inline void die(const char* program, const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", program, what.c_str());
  std::exit(1);
}

struct Window {
  Display* x = nullptr;
  ::Window win = 0;
  EGLDisplay dpy = EGL_NO_DISPLAY;
  EGLSurface surf = EGL_NO_SURFACE;
  EGLContext ctx = EGL_NO_CONTEXT;

  // Opens the window with an RGBA8 config and a GLES major.minor context, made current;
  // any failure ends the program with one line.
  Window(const char* program, int major, int minor, int size = 64) {
    x = XOpenDisplay(nullptr);
    if (!x) die(program, "cannot open the X display");
    win = XCreateSimpleWindow(x, DefaultRootWindow(x), 0, 0, static_cast<unsigned>(size),
                              static_cast<unsigned>(size), 0, 0, 0);
    XMapWindow(x, win);
    dpy = eglGetDisplay(reinterpret_cast<EGLNativeDisplayType>(x));
    if (!eglInitialize(dpy, nullptr, nullptr)) die(program, "eglInitialize failed");
    const EGLint renderable = major >= 3 ? 0x40 /* EGL_OPENGL_ES3_BIT */ : EGL_OPENGL_ES2_BIT;
    const EGLint attrs[] = {EGL_SURFACE_TYPE,
                            EGL_WINDOW_BIT,
                            EGL_RENDERABLE_TYPE,
                            renderable,
                            EGL_RED_SIZE,
                            8,
                            EGL_GREEN_SIZE,
                            8,
                            EGL_BLUE_SIZE,
                            8,
                            EGL_ALPHA_SIZE,
                            8,
                            EGL_NONE};
    EGLConfig cfg;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, attrs, &cfg, 1, &n) || n < 1)
      die(program, "no GLES " + std::to_string(major) + " RGBA8 EGL config");
    surf = eglCreateWindowSurface(dpy, cfg, static_cast<EGLNativeWindowType>(win), nullptr);
    eglBindAPI(EGL_OPENGL_ES_API);
    // EGL_CONTEXT_MAJOR/MINOR_VERSION (EGL 1.5; the major one is EGL_CONTEXT_CLIENT_VERSION).
    const EGLint ctx_attrs[] = {EGL_CONTEXT_CLIENT_VERSION, major, 0x30FB, minor, EGL_NONE};
    ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attrs);
    if (surf == EGL_NO_SURFACE || ctx == EGL_NO_CONTEXT)
      die(program, "cannot create the EGL surface or a GLES " + std::to_string(major) + "." +
                       std::to_string(minor) + " context");
    eglMakeCurrent(dpy, surf, surf, ctx);
    glViewport(0, 0, size, size);
  }
  ~Window() {
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, ctx);
    eglDestroySurface(dpy, surf);
    eglTerminate(dpy);
    XDestroyWindow(x, win);
    XCloseDisplay(x);
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  void swap() { eglSwapBuffers(dpy, surf); }
};

// A compiled shader of `type`; a compile error ends the program with one line (gl_shader.h).
inline GLuint shader(const char* program, GLenum type, const char* src) {
  return gl_app::shader(program, type, src);
}

}  // namespace gles_app
