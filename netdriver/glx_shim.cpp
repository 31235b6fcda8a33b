// Hand-written GLX wrappers: contexts and MakeCurrent become stream records, SwapBuffers
// closes a frame (after an optional read-back of the master's own frame), and
// glXGetProcAddress(ARB) hands out the shim's wrappers.
#include <GL/glx.h>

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

template <class F>
F real(const char* name) {
  return reinterpret_cast<F>(realGlxProc(name));
}

void noteSize(Display* dpy, GLXDrawable drawable) {
  static auto query = real<void (*)(Display*, GLXDrawable, int, unsigned*)>("glXQueryDrawable");
  if (!query || !drawable) return;
  unsigned w = 0, h = 0;
  query(dpy, drawable, GLX_WIDTH, &w);
  query(dpy, drawable, GLX_HEIGHT, &h);
  noteDrawableSize(w, h);
}

// Reads the back buffer as RGBA8 and writes DIR/frame_NNNNNN.png (rows top to bottom), the
// numbering of the replayer's dumps (slave/replay_file.h), so glcave compare pairs them.
void dumpMaster(Display* dpy, GLXDrawable drawable, uint64_t frame) {
  static auto query = real<void (*)(Display*, GLXDrawable, int, unsigned*)>("glXQueryDrawable");
  static auto getI = real<void (*)(GLenum, GLint*)>("glGetIntegerv");
  static auto store = real<void (*)(GLenum, GLint)>("glPixelStorei");
  static auto readBuf = real<void (*)(GLenum)>("glReadBuffer");
  static auto readPx =
      real<void (*)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*)>("glReadPixels");
  static auto bindBuf = real<void (*)(GLenum, GLuint)>("glBindBuffer");
  static auto bindFb = real<void (*)(GLenum, GLuint)>("glBindFramebuffer");
  if (!query || !getI || !store || !readBuf || !readPx) return;
  unsigned w = 0, h = 0;
  query(dpy, drawable, GLX_WIDTH, &w);
  query(dpy, drawable, GLX_HEIGHT, &h);
  if (!w || !h) return;
  const GLenum pack[] = {GL_PACK_ALIGNMENT, GL_PACK_ROW_LENGTH, GL_PACK_SKIP_ROWS,
                         GL_PACK_SKIP_PIXELS};
  GLint saved[4], read_buffer = 0, pack_buffer = 0, read_fb = 0;
  for (int i = 0; i < 4; ++i) getI(pack[i], &saved[i]);
  getI(GL_READ_BUFFER, &read_buffer);
  getI(0x88ED, &pack_buffer);  // GL_PIXEL_PACK_BUFFER_BINDING
  getI(0x8CAA, &read_fb);      // GL_READ_FRAMEBUFFER_BINDING
  if (bindBuf && pack_buffer) bindBuf(0x88EB, 0);
  if (bindFb && read_fb) bindFb(0x8CA8, 0);
  store(GL_PACK_ALIGNMENT, 1);
  store(GL_PACK_ROW_LENGTH, 0);
  store(GL_PACK_SKIP_ROWS, 0);
  store(GL_PACK_SKIP_PIXELS, 0);
  readBuf(GL_BACK);
  std::vector<uint8_t> px(size_t{w} * h * 4);
  readPx(0, 0, static_cast<GLsizei>(w), static_cast<GLsizei>(h), GL_RGBA, GL_UNSIGNED_BYTE,
         px.data());
  for (int i = 0; i < 4; ++i) store(pack[i], saved[i]);
  readBuf(static_cast<GLenum>(read_buffer));
  if (bindBuf && pack_buffer) bindBuf(0x88EB, static_cast<GLuint>(pack_buffer));
  if (bindFb && read_fb) bindFb(0x8CA8, static_cast<GLuint>(read_fb));

  writeMasterFrame(frame, w, h, px);
}

}  // namespace
}  // namespace glcave::nd

using namespace glcave::nd;

GLCAVE_EXPORT GLXContext glXCreateContext(Display* dpy, XVisualInfo* vis, GLXContext share,
                                          Bool direct) {
  static auto f =
      real<GLXContext (*)(Display*, XVisualInfo*, GLXContext, Bool)>("glXCreateContext");
  if (!f) return nullptr;
  GLXContext c = f(dpy, vis, share, direct);
  if (c) recordContextCreate(c, share);
  return c;
}

GLCAVE_EXPORT GLXContext glXCreateNewContext(Display* dpy, GLXFBConfig config, int type,
                                             GLXContext share, Bool direct) {
  static auto f =
      real<GLXContext (*)(Display*, GLXFBConfig, int, GLXContext, Bool)>("glXCreateNewContext");
  if (!f) return nullptr;
  GLXContext c = f(dpy, config, type, share, direct);
  if (c) recordContextCreate(c, share);
  return c;
}

GLCAVE_EXPORT GLXContext glXCreateContextAttribsARB(Display* dpy, GLXFBConfig config,
                                                    GLXContext share, Bool direct,
                                                    const int* attribs) {
  static auto f = real<GLXContext (*)(Display*, GLXFBConfig, GLXContext, Bool, const int*)>(
      "glXCreateContextAttribsARB");
  if (!f) return nullptr;
  GLXContext c = f(dpy, config, share, direct, attribs);
  if (c) recordContextCreate(c, share);
  return c;
}

GLCAVE_EXPORT Bool glXMakeCurrent(Display* dpy, GLXDrawable drawable, GLXContext ctx) {
  static auto f = real<Bool (*)(Display*, GLXDrawable, GLXContext)>("glXMakeCurrent");
  if (!f) return False;
  Bool ok = f(dpy, drawable, ctx);
  if (ok) {
    recordMakeCurrent(ctx);
    if (ctx) noteSize(dpy, drawable);
  }
  return ok;
}

GLCAVE_EXPORT Bool glXMakeContextCurrent(Display* dpy, GLXDrawable draw, GLXDrawable read,
                                         GLXContext ctx) {
  static auto f =
      real<Bool (*)(Display*, GLXDrawable, GLXDrawable, GLXContext)>("glXMakeContextCurrent");
  if (!f) return False;
  Bool ok = f(dpy, draw, read, ctx);
  if (ok) {
    recordMakeCurrent(ctx);
    if (ctx) noteSize(dpy, draw);
  }
  return ok;
}

GLCAVE_EXPORT void glXDestroyContext(Display* dpy, GLXContext ctx) {
  static auto f = real<void (*)(Display*, GLXContext)>("glXDestroyContext");
  if (ctx) recordContextDestroy(ctx);
  if (f) f(dpy, ctx);
  if (ctx) contextDestroyed();
}

GLCAVE_EXPORT void glXSwapBuffers(Display* dpy, GLXDrawable drawable) {
  static auto f = real<void (*)(Display*, GLXDrawable)>("glXSwapBuffers");
  bool stop = false;
  {
    Guard guard;
    if (guard.outer()) {
      if (dumpMasterFrame(framesDone() + 1)) dumpMaster(dpy, drawable, framesDone() + 1);
      stop = endFrame();
      noteSize(dpy, drawable);  // the next frame's size
    }
  }
  if (f) f(dpy, drawable);
  swapReturned();
  if (stop) {
    shutdown();
    std::exit(0);
  }
}

namespace {
using ProcFn = void (*)();
ProcFn getProc(const GLubyte* name_u) {
  const char* name = reinterpret_cast<const char*>(name_u);
  if (!name) return nullptr;
  if (void* w = wrapperFor(name)) return reinterpret_cast<ProcFn>(w);
  void* r = realGlxProc(name);
  if (r && std::strncmp(name, "glX", 3) != 0) {
    // A GL entry point outside the generated set (an extension): calls to it bypass the
    // stream. Say so once per name (first 64 names).
    static std::atomic<int> logged{0};
    if (logged.fetch_add(1) < 64)
      std::fprintf(stderr,
                   "glcave: %s is not intercepted (not in the GL model); it bypasses the stream\n",
                   name);
  }
  return reinterpret_cast<ProcFn>(r);
}
}  // namespace

GLCAVE_EXPORT __GLXextFuncPtr glXGetProcAddressARB(const GLubyte* name) {
  return getProc(name);
}
GLCAVE_EXPORT __GLXextFuncPtr glXGetProcAddress(const GLubyte* name) {
  return getProc(name);
}

void* glcave::nd::glxWrapperFor(const char* name) {
  struct Entry {
    const char* name;
    void* fn;
  };
  static const Entry kTable[] = {
      {"glXCreateContext", reinterpret_cast<void*>(&glXCreateContext)},
      {"glXCreateNewContext", reinterpret_cast<void*>(&glXCreateNewContext)},
      {"glXCreateContextAttribsARB", reinterpret_cast<void*>(&glXCreateContextAttribsARB)},
      {"glXMakeCurrent", reinterpret_cast<void*>(&glXMakeCurrent)},
      {"glXMakeContextCurrent", reinterpret_cast<void*>(&glXMakeContextCurrent)},
      {"glXDestroyContext", reinterpret_cast<void*>(&glXDestroyContext)},
      {"glXSwapBuffers", reinterpret_cast<void*>(&glXSwapBuffers)},
      {"glXGetProcAddress", reinterpret_cast<void*>(&glXGetProcAddress)},
      {"glXGetProcAddressARB", reinterpret_cast<void*>(&glXGetProcAddressARB)},
  };
  if (std::strncmp(name, "glX", 3) != 0) return nullptr;
  for (const Entry& e : kTable)
    if (std::strcmp(e.name, name) == 0) return e.fn;
  return nullptr;
}
