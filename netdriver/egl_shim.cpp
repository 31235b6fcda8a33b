// Hand-written EGL wrappers, the EGL side of glx_shim.cpp: contexts and MakeCurrent become
// stream records (a GLES context says so, with its major version, in the ContextCreate
// record's flags), SwapBuffers closes a frame (after an optional read-back of the master's
// own frame), and eglGetProcAddress hands out the shim's wrappers. The real EGL is
// libEGL.so.1, opened privately; the shim does not link it.
#include <EGL/egl.h>
#include <GL/gl.h>
#include <dlfcn.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "netdriver/recorder.h"

#define GLCAVE_EXPORT extern "C" __attribute__((visibility("default")))

namespace glcave::nd {
namespace {

void* libEGL() {
  static void* handle = dlopen("libEGL.so.1", RTLD_LAZY | RTLD_LOCAL);
  return handle;
}

// A real EGL function (never the shim's own wrapper), or nullptr.
void* realEglProc(const char* name) {
  void* h = libEGL();
  void* p = h ? realDlsym(h, name) : nullptr;
  if (p && p == eglWrapperFor(name)) p = nullptr;
  return p;
}

template <class F>
F realEgl(const char* name) {
  return reinterpret_cast<F>(realEglProc(name));
}

template <class F>
F realGl(const char* name) {
  return reinterpret_cast<F>(realGlxProc(name));
}

bool surfaceSize(EGLDisplay dpy, EGLSurface surface, unsigned* w, unsigned* h) {
  static auto query =
      realEgl<EGLBoolean (*)(EGLDisplay, EGLSurface, EGLint, EGLint*)>("eglQuerySurface");
  if (!query || surface == EGL_NO_SURFACE) return false;
  EGLint ew = 0, eh = 0;
  if (!query(dpy, surface, EGL_WIDTH, &ew) || !query(dpy, surface, EGL_HEIGHT, &eh)) return false;
  if (ew <= 0 || eh <= 0) return false;
  *w = static_cast<unsigned>(ew);
  *h = static_cast<unsigned>(eh);
  return true;
}

void noteSize(EGLDisplay dpy, EGLSurface surface) {
  unsigned w = 0, h = 0;
  if (surfaceSize(dpy, surface, &w, &h)) noteDrawableSize(w, h);
}

// The GLES major version of the current context, 0 for desktop GL (from GL_VERSION).
int currentGlesMajor() {
  static auto getStr = realGl<const GLubyte* (*)(GLenum)>("glGetString");
  const char* v = getStr ? reinterpret_cast<const char*>(getStr(GL_VERSION)) : nullptr;
  if (!v || std::strncmp(v, "OpenGL ES ", 10) != 0) return 0;
  return std::atoi(v + 10);
}

// Reads the back buffer as RGBA8 and writes DIR/frame_NNNNNN.png (rows top to bottom), as
// glx_shim.cpp does. On GLES 2 only GL_PACK_ALIGNMENT and the framebuffer binding exist;
// the program's state is restored either way.
void dumpMaster(EGLDisplay dpy, EGLSurface surface, uint64_t frame) {
  static auto getI = realGl<void (*)(GLenum, GLint*)>("glGetIntegerv");
  static auto store = realGl<void (*)(GLenum, GLint)>("glPixelStorei");
  static auto readBuf = realGl<void (*)(GLenum)>("glReadBuffer");
  static auto readPx =
      realGl<void (*)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*)>("glReadPixels");
  static auto bindBuf = realGl<void (*)(GLenum, GLuint)>("glBindBuffer");
  static auto bindFb = realGl<void (*)(GLenum, GLuint)>("glBindFramebuffer");
  unsigned w = 0, h = 0;
  if (!getI || !store || !readPx || !surfaceSize(dpy, surface, &w, &h)) return;
  const int es = currentGlesMajor();
  const bool full = es == 0 || es >= 3;  // pack rows/skips, read buffer, pack buffer
  const GLenum pack[] = {GL_PACK_ALIGNMENT, 0x0D02 /* ROW_LENGTH */, 0x0D03 /* SKIP_ROWS */,
                         0x0D04 /* SKIP_PIXELS */};
  const int npack = full ? 4 : 1;
  GLint saved[4] = {}, read_buffer = 0, pack_buffer = 0, read_fb = 0;
  for (int i = 0; i < npack; ++i) getI(pack[i], &saved[i]);
  // GL_READ_FRAMEBUFFER_BINDING, or GL_FRAMEBUFFER_BINDING on GLES 2 (same target there).
  const GLenum fb_binding = full ? 0x8CAA : 0x8CA6;
  const GLenum fb_target = full ? 0x8CA8 : 0x8D40;
  getI(fb_binding, &read_fb);
  if (full) {
    getI(0x0C02, &read_buffer);  // GL_READ_BUFFER
    getI(0x88ED, &pack_buffer);  // GL_PIXEL_PACK_BUFFER_BINDING
  }
  if (bindBuf && pack_buffer) bindBuf(0x88EB, 0);
  if (bindFb && read_fb) bindFb(fb_target, 0);
  for (int i = 0; i < npack; ++i) store(pack[i], i == 0 ? 1 : 0);
  if (full && readBuf) readBuf(GL_BACK);
  std::vector<uint8_t> px(size_t{w} * h * 4);
  readPx(0, 0, static_cast<GLsizei>(w), static_cast<GLsizei>(h), GL_RGBA, GL_UNSIGNED_BYTE,
         px.data());
  for (int i = 0; i < npack; ++i) store(pack[i], saved[i]);
  if (full && readBuf) readBuf(static_cast<GLenum>(read_buffer));
  if (bindBuf && pack_buffer) bindBuf(0x88EB, static_cast<GLuint>(pack_buffer));
  if (bindFb && read_fb) bindFb(fb_target, static_cast<GLuint>(read_fb));

  writeMasterFrame(frame, w, h, px);
}

// The ContextCreate flags of a context made now with `attribs`: the GLES major version
// (EGL_CONTEXT_CLIENT_VERSION == EGL_CONTEXT_MAJOR_VERSION, 1 when absent) when the bound
// API is EGL_OPENGL_ES_API, 0 for desktop GL.
uint16_t contextFlags(const EGLint* attribs) {
  static auto queryApi = realEgl<EGLenum (*)()>("eglQueryAPI");
  EGLenum api = queryApi ? queryApi() : EGL_OPENGL_ES_API;  // EGL's default API
  if (api != EGL_OPENGL_ES_API) return 0;
  EGLint major = 1;
  for (const EGLint* a = attribs; a && *a != EGL_NONE; a += 2)
    if (a[0] == EGL_CONTEXT_CLIENT_VERSION) major = a[1];
  if (major < 1) major = 1;
  return static_cast<uint16_t>(major) & kCtxFlagGlesMask;
}

}  // namespace
}  // namespace glcave::nd

using namespace glcave::nd;

GLCAVE_EXPORT EGLContext eglCreateContext(EGLDisplay dpy, EGLConfig config, EGLContext share,
                                          const EGLint* attribs) {
  static auto f =
      realEgl<EGLContext (*)(EGLDisplay, EGLConfig, EGLContext, const EGLint*)>("eglCreateContext");
  if (!f) return EGL_NO_CONTEXT;
  EGLContext c = f(dpy, config, share, attribs);
  if (c != EGL_NO_CONTEXT) recordContextCreate(c, share, contextFlags(attribs));
  return c;
}

GLCAVE_EXPORT EGLBoolean eglMakeCurrent(EGLDisplay dpy, EGLSurface draw, EGLSurface read,
                                        EGLContext ctx) {
  static auto f =
      realEgl<EGLBoolean (*)(EGLDisplay, EGLSurface, EGLSurface, EGLContext)>("eglMakeCurrent");
  if (!f) return EGL_FALSE;
  EGLBoolean ok = f(dpy, draw, read, ctx);
  if (ok) {
    recordMakeCurrent(ctx);
    if (ctx != EGL_NO_CONTEXT) noteSize(dpy, draw);
  }
  return ok;
}

GLCAVE_EXPORT EGLBoolean eglDestroyContext(EGLDisplay dpy, EGLContext ctx) {
  static auto f = realEgl<EGLBoolean (*)(EGLDisplay, EGLContext)>("eglDestroyContext");
  if (ctx != EGL_NO_CONTEXT) recordContextDestroy(ctx);
  EGLBoolean ok = f ? f(dpy, ctx) : EGL_FALSE;
  if (ok) contextDestroyed();
  return ok;
}

GLCAVE_EXPORT EGLBoolean eglSwapBuffers(EGLDisplay dpy, EGLSurface surface) {
  static auto f = realEgl<EGLBoolean (*)(EGLDisplay, EGLSurface)>("eglSwapBuffers");
  bool stop = false;
  {
    Guard guard;
    if (guard.outer()) {
      if (dumpMasterFrame(framesDone() + 1)) dumpMaster(dpy, surface, framesDone() + 1);
      stop = endFrame();
      noteSize(dpy, surface);  // the next frame's size
    }
  }
  EGLBoolean ok = f ? f(dpy, surface) : EGL_FALSE;
  swapReturned();
  if (stop) {
    shutdown();
    std::exit(0);
  }
  return ok;
}

GLCAVE_EXPORT __eglMustCastToProperFunctionPointerType eglGetProcAddress(const char* name) {
  using ProcFn = __eglMustCastToProperFunctionPointerType;
  static auto f = realEgl<ProcFn (*)(const char*)>("eglGetProcAddress");
  if (!name) return nullptr;
  if (void* w = wrapperFor(name)) return reinterpret_cast<ProcFn>(w);
  ProcFn r = f ? f(name) : nullptr;
  if (r && std::strncmp(name, "gl", 2) == 0 && std::strncmp(name, "glX", 3) != 0) {
    // A GL entry point outside the generated set (an extension): calls to it bypass the
    // stream. Say so once per name (first 64 names).
    static std::atomic<int> logged{0};
    if (logged.fetch_add(1) < 64)
      std::fprintf(stderr,
                   "glcave: %s is not intercepted (not in the GL model); it bypasses the stream\n",
                   name);
  }
  return r;
}

void* glcave::nd::eglWrapperFor(const char* name) {
  struct Entry {
    const char* name;
    void* fn;
  };
  static const Entry kTable[] = {
      {"eglCreateContext", reinterpret_cast<void*>(&eglCreateContext)},
      {"eglMakeCurrent", reinterpret_cast<void*>(&eglMakeCurrent)},
      {"eglDestroyContext", reinterpret_cast<void*>(&eglDestroyContext)},
      {"eglSwapBuffers", reinterpret_cast<void*>(&eglSwapBuffers)},
      {"eglGetProcAddress", reinterpret_cast<void*>(&eglGetProcAddress)},
  };
  if (!name || std::strncmp(name, "egl", 3) != 0) return nullptr;
  for (const Entry& e : kTable)
    if (std::strcmp(e.name, name) == 0) return e.fn;
  return nullptr;
}
