// Internal to the display back ends: the few GL entry points they call themselves (resolved
// through the back end's getProcAddress, never linked), the context's GL version, and the
// framebuffer-0 read-back shared by EGL and OSMesa.
#pragma once

#define GL_GLEXT_PROTOTYPES  // declarations for decltype only; nothing links libGL
#include <GL/gl.h>
#include <GL/glext.h>

#include <functional>
#include <memory>
#include <string>

#include "slave/display.h"

namespace glcave::slave::detail {

struct GlFunctions {
#define GLCAVE_DISPLAY_GL(name) decltype(&::name) name = nullptr;
#include "slave/display_gl_list.h"
#undef GLCAVE_DISPLAY_GL
  // Resolves every entry point; false with *missing set to the first that is absent.
  bool load(const std::function<void*(const char*)>& get, std::string* missing);
};

struct GlVersion {
  bool es = false;
  int major = 0, minor = 0;
  bool atLeast(int mj, int mn) const { return major > mj || (major == mj && minor >= mn); }
};

// Parses glGetString(GL_VERSION) of the current context ("4.5 (Compatibility Profile) Mesa",
// "OpenGL ES 3.2 Mesa").
GlVersion currentGlVersion(const GlFunctions& gl);

// Reads `framebuffer` (0, or the FBO standing in for it) of the current context as RGBA8,
// top row first, restoring the program's bindings, read buffer and pack state. `buffer`: the
// buffer to read (GL_BACK_LEFT, GL_COLOR_ATTACHMENT1, ...); 0: the one the program draws
// into (colour attachment 0 of a stand-in FBO).
Image readFramebuffer0(const GlFunctions& gl, const GlVersion& version, unsigned framebuffer,
                       int width, int height, unsigned buffer = 0);

std::unique_ptr<Display> createEglDisplay(const DisplayConfig& config, std::string* error);
std::unique_ptr<Display> createOsmesaDisplay(const DisplayConfig& config, std::string* error);
std::unique_ptr<Display> createGlfwDisplay(const DisplayConfig& config, std::string* error);

}  // namespace glcave::slave::detail
