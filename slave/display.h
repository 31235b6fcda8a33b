// Display back ends of the replaying slave, behind one interface (DESIGN principle 6): a
// headless EGL back end (Mesa llvmpipe, the default; needs no display), OSMesa, and a GLFW
// window on an X11 display (a wall's projector). The replayer renders into the display's default
// framebuffer (what a program calls framebuffer 0), sized like the master's drawable, and reads
// frames back for dumps. docs/slave-display.md says what framebuffer 0 is on each back end.
//
// Calling GL: resolve every GL entry point through getProcAddress(). The library links no
// libGL/libOpenGL, and OSMesa is loaded with dlopen(RTLD_LOCAL) so its own gl* exports never
// capture another back end's calls. One thread drives a display (EGL/OSMesa current-context
// state is per thread); keep one Display alive at a time per thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/image_io.h"

namespace glcave::slave {

struct DisplayConfig {
  std::string backend = "egl";  // "egl" (headless), "osmesa" or "glfw" (a window)
  int width = 640;              // initial drawable size; resize() follows the master's
  int height = 480;
  // Desktop GL compatibility profile by default (fixed-function programs need it); a GLES
  // context when gles_version > 0 (2 or 3), for EGL/GLES programs such as es2gears. EGL only.
  int gles_version = 0;
  // EGL only. Which EGL platform: "auto" (surfaceless, then EGL_EXT_platform_device),
  // "surfaceless" (EGL_MESA_platform_surfaceless) or "device" (the first EGL device that
  // initialises: a GPU's DRM node, or Mesa's software device).
  std::string egl_platform = "auto";
  // EGL only. What stands for framebuffer 0: "auto" (a pbuffer when the config supports
  // EGL_PBUFFER_BIT, else an FBO), "pbuffer" or "fbo". See defaultFramebuffer().
  std::string egl_framebuffer0 = "auto";
  // GLFW only: the window's title, and full screen on the primary monitor (the drawable is
  // then the monitor's size).
  std::string title = "glcave";
  bool fullscreen = false;
  // GLFW only: quad-buffer stereo. `stereo` asks for a stereo framebuffer (GLFW_STEREO:
  // GL_BACK_LEFT and GL_BACK_RIGHT); where the display has none the window opens without it
  // and stereoRefused() says why. `emulate_quad_buffer` (tests without stereo hardware) makes
  // framebuffer 0 an FBO of the window's size whose colour attachments 0 and 1 stand for the
  // left and right buffers (defaultFramebuffer() is its name; every context joins context 0's
  // share group, as on EGL's FBO path); the window itself then shows nothing.
  bool stereo = false;
  bool emulate_quad_buffer = false;
};

// An RGBA8 image, rows top to bottom (the same type the PNG writer takes).
using Image = glcave::Image;

class Display {
 public:
  virtual ~Display() = default;
  // Creates a back end and makes its first context current on the calling thread, with
  // framebuffer 0 bound, viewport and scissor box at the drawable size. Returns nullptr with
  // a one-line *error naming the back end and what failed (for EGL, the eglGetError name).
  static std::unique_ptr<Display> create(const DisplayConfig& config, std::string* error);

  virtual const char* name() const = 0;
  // The GL entry point `proc` of this display's GL (eglGetProcAddress/OSMesaGetProcAddress),
  // or nullptr.
  virtual void* getProcAddress(const char* proc) = 0;

  // Contexts: 0 is the one created with the display and lives as long as it.
  // createContext(share) makes another one sharing objects with context `share` (as the
  // master's program did), or sharing nothing when share is -1; returns its id or -1. It
  // does not change the current context. When framebuffer 0 is an FBO (see below) every
  // context joins context 0's share group, since all must reach the same renderbuffers; the
  // replayer's name maps hide the extra sharing.
  virtual int createContext(int share) = 0;
  // Makes `context` current on the calling thread with this display's drawable. The first
  // time, a context's viewport and scissor box are set to the drawable size (as a window
  // system does) and, on the FBO path, its framebuffer 0 stand-in is bound. On EGL every
  // context draws into the same framebuffer 0; on OSMesa (gallium, Mesa 22.3) each context
  // has its own colour/depth buffers behind the one client buffer, so what one context drew
  // is not seen by readFrame in another.
  virtual bool makeCurrent(int context) = 0;
  virtual void destroyContext(int context) = 0;

  // The GL framebuffer name to use wherever the program names framebuffer 0, for the
  // current context: 0 on a pbuffer or OSMesa, an FBO name (different per context) on EGL's
  // FBO path. When it is not 0 the replayer must redirect glBindFramebuffer(.., 0) to it,
  // map it back to 0 in framebuffer-binding queries, and translate GL_BACK/GL_FRONT(_LEFT)
  // in glDrawBuffer(s)/glReadBuffer to GL_COLOR_ATTACHMENT0 (and GL_COLOR/GL_DEPTH/GL_STENCIL
  // of glInvalidateFramebuffer to attachment names).
  virtual unsigned defaultFramebuffer() const = 0;

  // Sets the drawable size (the master's window size); contents are undefined afterwards.
  // Needs a current context; the viewport is left alone (the program's reshape sets it).
  virtual bool resize(int width, int height) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Reads framebuffer 0 of the current context (the buffer the program draws into there;
  // colour attachment 0 on the FBO path) as RGBA8, top row first, after glFinish. The
  // program's framebuffer bindings, read buffer and pack state are restored. Contents
  // survive swap() on every back end here, so it may be called before or after it. An empty
  // image (width 0) when there is no current context.
  virtual Image readFrame() = 0;
  // Quad-buffer stereo: framebuffer 0 has a left and a right buffer (a stereo window), or an
  // FBO stands in for one (DisplayConfig::emulate_quad_buffer). readFrame() then reads the
  // left eye's, readEye(1) the right eye's.
  virtual bool quadBuffer() const { return false; }
  // One eye's buffer (0 left, 1 right) as readFrame reads framebuffer 0; readFrame() on a
  // display without quadBuffer().
  virtual Image readEye(int eye) {
    (void)eye;
    return readFrame();
  }
  // Why DisplayConfig::stereo was not granted (one line; empty when it was or was not asked).
  const std::string& stereoRefused() const { return stereo_refused_; }

  // Ends the frame (eglSwapBuffers, a no-op on a pbuffer, then glFlush; glFinish on OSMesa).
  virtual void swap() = 0;

  // Before anything is drawn: starts over with a GLES `gles_version` context 0 (and no other
  // contexts) on the same drawable. False when this back end cannot (the replayer then makes
  // a headless EGL display instead); EGL and OSMesa leave it to that, GLFW reopens its window.
  virtual bool reopenAsGles(int gles_version) {
    (void)gles_version;
    return false;
  }

  // Why the last createContext/makeCurrent/resize returned failure, one line naming the back
  // end (and the EGL error).
  const std::string& lastError() const { return last_error_; }

 protected:
  std::string last_error_;
  std::string stereo_refused_;
};

}  // namespace glcave::slave
