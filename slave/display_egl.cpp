// Headless EGL back end: Mesa's surfaceless platform (EGL_MESA_platform_surfaceless), or an
// EGL device (EGL_EXT_platform_device) where that is missing. Framebuffer 0 is a pbuffer
// when the chosen config supports EGL_PBUFFER_BIT, else an FBO per context on renderbuffers
// shared by every context (needs EGL_KHR_surfaceless_context).
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <map>
#include <mutex>

#include "slave/display_gl.h"

namespace glcave::slave::detail {

namespace {

const char* eglErrorName(EGLint e) {
  switch (e) {
#define NAME(x) \
  case x:       \
    return #x;
    NAME(EGL_SUCCESS)
    NAME(EGL_NOT_INITIALIZED)
    NAME(EGL_BAD_ACCESS)
    NAME(EGL_BAD_ALLOC)
    NAME(EGL_BAD_ATTRIBUTE)
    NAME(EGL_BAD_CONFIG)
    NAME(EGL_BAD_CONTEXT)
    NAME(EGL_BAD_CURRENT_SURFACE)
    NAME(EGL_BAD_DISPLAY)
    NAME(EGL_BAD_MATCH)
    NAME(EGL_BAD_NATIVE_PIXMAP)
    NAME(EGL_BAD_NATIVE_WINDOW)
    NAME(EGL_BAD_PARAMETER)
    NAME(EGL_BAD_SURFACE)
    NAME(EGL_CONTEXT_LOST)
#undef NAME
    default:
      return "unknown EGL error";
  }
}

// "egl: <what> failed (EGL_BAD_MATCH)", with eglGetError read now.
std::string eglFailure(const std::string& what) {
  return "egl: " + what + " failed (" + eglErrorName(eglGetError()) + ")";
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const std::string s = std::string(" ") + list + " ";
  return s.find(std::string(" ") + name + " ") != std::string::npos;
}

// EGLDisplays are per process (one per platform and native display), and eglTerminate ends
// every user's; count our users so only the last one terminates.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;

bool initializeDisplay(EGLDisplay dpy) {
  std::lock_guard lock(g_display_mutex);
  EGLint major = 0, minor = 0;
  if (!eglInitialize(dpy, &major, &minor)) return false;
  ++g_display_users[dpy];
  return true;
}

void releaseDisplay(EGLDisplay dpy) {
  std::lock_guard lock(g_display_mutex);
  if (--g_display_users[dpy] == 0) {
    g_display_users.erase(dpy);
    eglTerminate(dpy);
  }
}

struct OpenedDisplay {
  EGLDisplay dpy = EGL_NO_DISPLAY;
  std::string platform;  // "surfaceless", "device software", "device /dev/dri/renderD128"
};

bool openSurfaceless(PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay, OpenedDisplay* out,
                     std::string* error) {
  EGLDisplay dpy = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (dpy == EGL_NO_DISPLAY) {
    *error = eglFailure("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
    return false;
  }
  if (!initializeDisplay(dpy)) {
    *error = eglFailure("eglInitialize on the surfaceless platform");
    return false;
  }
  *out = {dpy, "surfaceless"};
  return true;
}

bool openDevice(PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay, OpenedDisplay* out,
                std::string* error) {
  auto queryDevices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (!queryDevices || !queryDeviceString) {
    *error = "egl: EGL_EXT_device_enumeration/EGL_EXT_device_query entry points missing";
    return false;
  }
  EGLDeviceEXT devices[16];
  EGLint count = 0;
  if (!queryDevices(16, devices, &count)) {
    *error = eglFailure("eglQueryDevicesEXT");
    return false;
  }
  if (count == 0) {
    *error = "egl: eglQueryDevicesEXT found no EGL device";
    return false;
  }
  std::string tried;
  for (EGLint i = 0; i < count; ++i) {
    const char* exts = queryDeviceString(devices[i], EGL_EXTENSIONS);
    const char* file = hasExtension(exts, "EGL_EXT_device_drm")
                           ? queryDeviceString(devices[i], EGL_DRM_DEVICE_FILE_EXT)
                           : nullptr;
    std::string label = hasExtension(exts, "EGL_MESA_device_software") ? "software"
                        : file                                         ? file
                                                                       : "#" + std::to_string(i);
    EGLDisplay dpy = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (dpy != EGL_NO_DISPLAY && initializeDisplay(dpy)) {
      *out = {dpy, "device " + label};
      return true;
    }
    tried += (tried.empty() ? "" : ", ") + label + " " + eglErrorName(eglGetError());
  }
  *error = "egl: no EGL device initialises (" + tried + ")";
  return false;
}

class EglDisplay final : public Display {
 public:
  ~EglDisplay() override {
    eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    for (auto& [id, c] : contexts_) eglDestroyContext(dpy_, c.context);
    if (surface_ != EGL_NO_SURFACE) eglDestroySurface(dpy_, surface_);
    releaseDisplay(dpy_);
  }

  static std::unique_ptr<Display> create(const DisplayConfig& config, std::string* error) {
    if (config.gles_version != 0 && config.gles_version != 2 && config.gles_version != 3) {
      *error = "egl: gles_version " + std::to_string(config.gles_version) +
               " is not supported (0 for desktop GL, 2 or 3)";
      return nullptr;
    }
    const std::string& fb0 = config.egl_framebuffer0;
    if (fb0 != "auto" && fb0 != "pbuffer" && fb0 != "fbo") {
      *error = "egl: egl_framebuffer0 '" + fb0 + "' is not auto, pbuffer or fbo";
      return nullptr;
    }
    const std::string& platform = config.egl_platform;
    if (platform != "auto" && platform != "surfaceless" && platform != "device") {
      *error = "egl: egl_platform '" + platform + "' is not auto, surfaceless or device";
      return nullptr;
    }
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!client) {
      *error = eglFailure(
          "eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS) (EGL 1.5 or "
          "EGL_EXT_client_extensions needed)");
      return nullptr;
    }
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay || !hasExtension(client, "EGL_EXT_platform_base")) {
      *error = "egl: EGL_EXT_platform_base missing; cannot open a headless display";
      return nullptr;
    }
    OpenedDisplay opened;
    std::string surfaceless_error, device_error;
    bool ok = false;
    if (platform != "device") {
      if (hasExtension(client, "EGL_MESA_platform_surfaceless"))
        ok = openSurfaceless(getPlatformDisplay, &opened, &surfaceless_error);
      else
        surfaceless_error = "egl: EGL_MESA_platform_surfaceless missing";
    }
    if (!ok && platform != "surfaceless") {
      if (hasExtension(client, "EGL_EXT_platform_device"))
        ok = openDevice(getPlatformDisplay, &opened, &device_error);
      else
        device_error = "egl: EGL_EXT_platform_device missing";
    }
    if (!ok) {
      *error = surfaceless_error.empty() ? device_error
               : device_error.empty()    ? surfaceless_error
                                         : surfaceless_error + "; " + device_error.substr(5);
      return nullptr;
    }
    std::unique_ptr<EglDisplay> d(new EglDisplay(opened, config));
    if (!d->init(fb0, error)) return nullptr;
    return d;
  }

  const char* name() const override { return "egl"; }

  void* getProcAddress(const char* proc) override {
    return reinterpret_cast<void*>(eglGetProcAddress(proc));
  }

  int createContext(int share) override {
    EGLContext share_context = EGL_NO_CONTEXT;
    if (share >= 0) {
      auto it = contexts_.find(share);
      if (it == contexts_.end())
        return fail("egl: createContext: no context " + std::to_string(share) + " to share with"),
               -1;
      share_context = it->second.context;
    }
    // On the FBO path every context must reach the renderbuffers of framebuffer 0.
    if (!pbuffer_ && share_context == EGL_NO_CONTEXT && !contexts_.empty())
      share_context = contexts_.at(0).context;
    if (!bindApi()) return -1;
    EGLint attribs[5] = {EGL_NONE};
    if (gles_version_ > 0) {
      attribs[0] = EGL_CONTEXT_MAJOR_VERSION;
      attribs[1] = gles_version_;
      attribs[2] = EGL_NONE;
    }
    // Desktop GL: no version and no profile bits, so Mesa gives its highest compatibility
    // profile (glBegin/glEnd, display lists, fixed function) rather than a core one.
    EGLContext c = eglCreateContext(dpy_, config_, share_context, attribs);
    if (c == EGL_NO_CONTEXT) return fail(eglFailure(contextLabel() + " eglCreateContext")), -1;
    int id = next_id_++;
    contexts_[id].context = c;
    return id;
  }

  bool makeCurrent(int context) override {
    auto it = contexts_.find(context);
    if (it == contexts_.end())
      return fail("egl: makeCurrent: no context " + std::to_string(context));
    if (!bindApi()) return false;
    if (!eglMakeCurrent(dpy_, surface_, surface_, it->second.context))
      return fail(eglFailure("eglMakeCurrent(context " + std::to_string(context) + ")"));
    current_ = context;
    Context& c = it->second;
    if (!c.initialised) return initialiseCurrent(c);
    return true;
  }

  void destroyContext(int context) override {
    auto it = contexts_.find(context);
    if (context == 0 || it == contexts_.end()) return;
    if (current_ == context) {
      eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      current_ = -1;
    }
    eglDestroyContext(dpy_, it->second.context);
    contexts_.erase(it);
  }

  unsigned defaultFramebuffer() const override {
    auto it = contexts_.find(current_);
    return it == contexts_.end() ? 0 : it->second.fbo;
  }

  bool resize(int width, int height) override {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
      return fail("egl: resize to " + std::to_string(width) + "x" + std::to_string(height) +
                  " is out of range");
    if (current_ < 0) return fail("egl: resize needs a current context");
    if (pbuffer_) {
      EGLSurface s = createPbuffer(width, height);
      if (s == EGL_NO_SURFACE) return false;
      if (!eglMakeCurrent(dpy_, s, s, contexts_.at(current_).context)) {
        fail(eglFailure("eglMakeCurrent on the resized pbuffer"));
        eglDestroySurface(dpy_, s);
        return false;
      }
      eglDestroySurface(dpy_, surface_);  // other contexts pick up `s` at their makeCurrent
      surface_ = s;
    } else if (!allocateRenderbuffers(width, height)) {
      return false;
    }
    width_ = width;
    height_ = height;
    return true;
  }

  int width() const override { return width_; }
  int height() const override { return height_; }

  Image readFrame() override {
    auto it = contexts_.find(current_);
    if (it == contexts_.end()) return {};
    return readFramebuffer0(gl_, it->second.version, it->second.fbo, width_, height_);
  }

  void swap() override {
    if (current_ < 0) return;
    if (pbuffer_) eglSwapBuffers(dpy_, surface_);  // no effect on a pbuffer; kept for symmetry
    gl_.glFlush();
  }

 private:
  struct Context {
    EGLContext context = EGL_NO_CONTEXT;
    bool initialised = false;
    GlVersion version;
    GLuint fbo = 0;
  };

  EglDisplay(const OpenedDisplay& opened, const DisplayConfig& config)
      : dpy_(opened.dpy),
        platform_(opened.platform),
        gles_version_(config.gles_version),
        width_(config.width),
        height_(config.height) {}

  bool fail(const std::string& message) {
    last_error_ = message;
    return false;
  }

  std::string contextLabel() const {
    return gles_version_ ? "GLES " + std::to_string(gles_version_) : "desktop GL compatibility";
  }

  bool bindApi() {
    if (!eglBindAPI(gles_version_ ? EGL_OPENGL_ES_API : EGL_OPENGL_API))
      return fail(eglFailure(std::string("eglBindAPI(") +
                             (gles_version_ ? "EGL_OPENGL_ES_API" : "EGL_OPENGL_API") + ")"));
    return true;
  }

  // Picks an RGBA8, depth 24, stencil 8 config for the API; prefers one with EGL_PBUFFER_BIT.
  bool chooseConfig(const std::string& fb0, std::string* error) {
    const EGLint renderable = gles_version_ == 3   ? EGL_OPENGL_ES3_BIT
                              : gles_version_ == 2 ? EGL_OPENGL_ES2_BIT
                                                   : EGL_OPENGL_BIT;
    for (bool want_pbuffer : {true, false}) {
      if (want_pbuffer && fb0 == "fbo") continue;
      if (!want_pbuffer && fb0 == "pbuffer") break;
      const EGLint attribs[] = {EGL_SURFACE_TYPE,
                                want_pbuffer ? EGL_PBUFFER_BIT : 0,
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
                                EGL_DEPTH_SIZE,
                                24,
                                EGL_STENCIL_SIZE,
                                8,
                                EGL_NONE};
      EGLConfig configs[256];
      EGLint n = 0;
      if (!eglChooseConfig(dpy_, attribs, configs, 256, &n)) {
        *error = eglFailure("eglChooseConfig");
        return false;
      }
      // eglChooseConfig returns "at least" matches (10-bit colour too); take exact RGBA8.
      for (EGLint i = 0; i < n; ++i) {
        EGLint r = 0, g = 0, b = 0, a = 0;
        eglGetConfigAttrib(dpy_, configs[i], EGL_RED_SIZE, &r);
        eglGetConfigAttrib(dpy_, configs[i], EGL_GREEN_SIZE, &g);
        eglGetConfigAttrib(dpy_, configs[i], EGL_BLUE_SIZE, &b);
        eglGetConfigAttrib(dpy_, configs[i], EGL_ALPHA_SIZE, &a);
        if (r == 8 && g == 8 && b == 8 && a == 8) {
          config_ = configs[i];
          pbuffer_ = want_pbuffer;
          return true;
        }
      }
    }
    *error = "egl: no RGBA8 depth 24 stencil 8 " + contextLabel() + " config" +
             (fb0 == "pbuffer" ? " with EGL_PBUFFER_BIT" : "") + " on " + platform_ +
             " (EGL_BAD_CONFIG)";
    return false;
  }

  EGLSurface createPbuffer(int width, int height) {
    const EGLint attribs[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
    EGLSurface s = eglCreatePbufferSurface(dpy_, config_, attribs);
    if (s == EGL_NO_SURFACE)
      fail(eglFailure("eglCreatePbufferSurface(" + std::to_string(width) + "x" +
                      std::to_string(height) + ")"));
    return s;
  }

  bool init(const std::string& fb0, std::string* error) {
    if (!chooseConfig(fb0, error)) return false;
    if (!pbuffer_ &&
        !hasExtension(eglQueryString(dpy_, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
      *error = "egl: no pbuffer config and no EGL_KHR_surfaceless_context on " + platform_ +
               " (EGL_BAD_MATCH)";
      return false;
    }
    if (pbuffer_) {
      surface_ = createPbuffer(width_, height_);
      if (surface_ == EGL_NO_SURFACE) return *error = last_error_, false;
    }
    if (createContext(-1) != 0 || !makeCurrent(0)) return *error = last_error_, false;
    return true;
  }

  // First makeCurrent of a context: resolve GL, and give the context what a window system
  // would: on the FBO path its own FBO on the shared renderbuffers, bound; viewport and
  // scissor box at the drawable size (EGL does that for a pbuffer by itself).
  bool initialiseCurrent(Context& c) {
    if (!gl_loaded_) {
      std::string missing;
      if (!gl_.load([](const char* p) { return reinterpret_cast<void*>(eglGetProcAddress(p)); },
                    &missing))
        return fail("egl: eglGetProcAddress(" + missing + ") returned nothing");
      gl_loaded_ = true;
    }
    c.version = currentGlVersion(gl_);
    if (!pbuffer_) {
      if (!c.version.es && !c.version.atLeast(3, 0))
        return fail("egl: the FBO stand-in for framebuffer 0 needs GL 3.0 (got " +
                    std::to_string(c.version.major) + "." + std::to_string(c.version.minor) + ")");
      if (!color_rb_ && !allocateRenderbuffers(width_, height_)) return false;
      gl_.glGenFramebuffers(1, &c.fbo);
      gl_.glBindFramebuffer(GL_FRAMEBUFFER, c.fbo);
      gl_.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                    color_rb_);
      gl_.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                    depth_stencil_rb_);
      gl_.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                    depth_stencil_rb_);
      GLenum status = gl_.glCheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE)
        return fail("egl: the FBO standing in for framebuffer 0 is incomplete (status 0x" +
                    hex(status) + ")");
      gl_.glViewport(0, 0, width_, height_);
      gl_.glScissor(0, 0, width_, height_);
    }
    c.initialised = true;
    return true;
  }

  // (Re)allocates the shared RGBA8 and depth 24/stencil 8 renderbuffers of the FBO path in
  // the current context; FBOs of other contexts see the new storage.
  bool allocateRenderbuffers(int width, int height) {
    if (!color_rb_) {
      gl_.glGenRenderbuffers(1, &color_rb_);
      gl_.glGenRenderbuffers(1, &depth_stencil_rb_);
    }
    GLint saved = 0;
    gl_.glGetIntegerv(GL_RENDERBUFFER_BINDING, &saved);
    while (gl_.glGetError() != GL_NO_ERROR) {
    }
    gl_.glBindRenderbuffer(GL_RENDERBUFFER, color_rb_);
    gl_.glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    gl_.glBindRenderbuffer(GL_RENDERBUFFER, depth_stencil_rb_);
    gl_.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
    gl_.glBindRenderbuffer(GL_RENDERBUFFER, GLuint(saved));
    if (GLenum e = gl_.glGetError(); e != GL_NO_ERROR)
      return fail("egl: renderbuffer storage " + std::to_string(width) + "x" +
                  std::to_string(height) + " for framebuffer 0 failed (GL error 0x" + hex(e) + ")");
    return true;
  }

  static std::string hex(unsigned v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04X", v);
    return buf;
  }

  EGLDisplay dpy_;
  std::string platform_;
  int gles_version_;
  int width_, height_;
  EGLConfig config_ = nullptr;
  bool pbuffer_ = false;
  EGLSurface surface_ = EGL_NO_SURFACE;
  std::map<int, Context> contexts_;
  int next_id_ = 0;
  int current_ = -1;
  GlFunctions gl_;
  bool gl_loaded_ = false;
  GLuint color_rb_ = 0, depth_stencil_rb_ = 0;
};

}  // namespace

std::unique_ptr<Display> createEglDisplay(const DisplayConfig& config, std::string* error) {
  return EglDisplay::create(config, error);
}

}  // namespace glcave::slave::detail
