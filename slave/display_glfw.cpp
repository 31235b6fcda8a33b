// GLFW window back end: the wall's picture in a real window on an X11 display (a projector
// PC of the CAVE), optionally full screen. Framebuffer 0 is the window's back buffer.
//
// Several contexts: GLFW ties each context to a window, but a program's contexts all draw
// into one drawable. Context 0 belongs to the visible window; each further context is made
// with a hidden window sharing with its share context, and is made current on the *visible*
// window with glXMakeCurrent (its GLX context and the visible window share the same
// framebuffer configuration, which GLX requires). So this back end needs GLFW's X11/GLX
// platform (not Wayland); it says so when the platform is another.
//
// Quad-buffer stereo (DisplayConfig::stereo): the window asks for a stereo framebuffer
// (GLFW_STEREO, a hard constraint in GLFW); where none is offered (Xvfb, Mesa's llvmpipe) it
// opens without and stereoRefused() says why. With emulate_quad_buffer an FBO of the window's
// size stands for framebuffer 0, its colour attachments 0 and 1 for the left and right
// buffers, for tests of the stereo replay without stereo hardware.
#include "slave/display_gl.h"  // first: its GL_GLEXT_PROTOTYPES must precede any GL header

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#define GLFW_EXPOSE_NATIVE_GLX
#include <GLFW/glfw3native.h>
#include <dlfcn.h>

#include <cstdio>
#include <map>
#include <mutex>

namespace glcave::slave::detail {

namespace {

// glXMakeCurrent and glXGetProcAddressARB from the libGL that GLFW loaded (GLFW dlopens
// libGL.so.1 itself). GLX entry points do not depend on the current context, and GLFW's own
// glfwGetProcAddress answers only while GLFW made the context current.
void* libGl() {
  static void* h = [] {
    void* l = dlopen("libGL.so.1", RTLD_NOW | RTLD_LOCAL);
    return l ? l : dlopen("libGLX.so.0", RTLD_NOW | RTLD_LOCAL);
  }();
  return h;
}
using MakeCurrentFn = int (*)(::Display*, unsigned long, GLXContext);
MakeCurrentFn glxMakeCurrent() {
  static auto fn =
      libGl() ? reinterpret_cast<MakeCurrentFn>(dlsym(libGl(), "glXMakeCurrent")) : nullptr;
  return fn;
}
using GetProcFn = void* (*)(const unsigned char*);
GetProcFn glxGetProcAddress() {
  static auto fn =
      libGl() ? reinterpret_cast<GetProcFn>(dlsym(libGl(), "glXGetProcAddressARB")) : nullptr;
  return fn;
}

std::string glfwLastError() {
  const char* what = nullptr;
  int code = glfwGetError(&what);
  if (code == GLFW_NO_ERROR) return "no GLFW error reported";
  return what ? what : "GLFW error " + std::to_string(code);
}

class GlfwDisplay final : public Display {
 public:
  ~GlfwDisplay() override {
    auto mc = glxMakeCurrent();
    if (mc) mc(x_display_, 0, nullptr);
    for (auto& [id, c] : contexts_) glfwDestroyWindow(c.window);
    glfwTerminate();
  }

  static std::unique_ptr<Display> create(const DisplayConfig& config, std::string* error) {
    // One window display per process: GLFW is process-global.
    static std::mutex once;
    std::lock_guard lock(once);
    if (!glfwInit()) {
      *error = "glfw: cannot initialise (" + glfwLastError() + "; is DISPLAY set?)";
      return nullptr;
    }
    if (!glfwGetX11Display()) {
      glfwTerminate();
      *error = "glfw: the window back end needs an X11 display (GLX); this GLFW has none";
      return nullptr;
    }
    if (!glxMakeCurrent() || !glxGetProcAddress()) {
      glfwTerminate();
      *error = "glfw: cannot find glXMakeCurrent and glXGetProcAddressARB in libGL.so.1";
      return nullptr;
    }
    std::unique_ptr<GlfwDisplay> d(new GlfwDisplay(config));
    if (d->createContext(-1) != 0 || !d->makeCurrent(0)) {
      *error = d->lastError();
      return nullptr;
    }
    return d;
  }

  const char* name() const override { return "glfw"; }

  void* getProcAddress(const char* proc) override {
    return glxGetProcAddress()(reinterpret_cast<const unsigned char*>(proc));
  }

  bool quadBuffer() const override { return stereo_ || config_.emulate_quad_buffer; }

  int createContext(int share) override {
    GLFWwindow* share_window = nullptr;
    if (config_.emulate_quad_buffer && !contexts_.empty()) {
      share = 0;  // every context reaches the stand-in's renderbuffers
    }
    if (share >= 0) {
      auto it = contexts_.find(share);
      if (it == contexts_.end())
        return fail("glfw: createContext: no context " + std::to_string(share) + " to share with"),
               -1;
      share_window = it->second.window;
    }
    bool first = contexts_.empty();
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_NATIVE_CONTEXT_API);
    if (config_.gles_version > 0) {
      glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
      glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, config_.gles_version);
      glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
    }
    // No version for desktop GL: the highest compatibility context (fixed function too).
    glfwWindowHint(GLFW_RED_BITS, 8);
    glfwWindowHint(GLFW_GREEN_BITS, 8);
    glfwWindowHint(GLFW_BLUE_BITS, 8);
    glfwWindowHint(GLFW_ALPHA_BITS, 8);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    // Asked for on the window; the hidden windows of further contexts have the window's
    // framebuffer configuration (they are made current on it).
    const bool ask_stereo = first ? config_.stereo && !config_.emulate_quad_buffer : stereo_;
    glfwWindowHint(GLFW_STEREO, ask_stereo ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    glfwWindowHint(GLFW_VISIBLE, first ? GLFW_TRUE : GLFW_FALSE);
    GLFWmonitor* monitor = first && config_.fullscreen ? glfwGetPrimaryMonitor() : nullptr;
    int w = first ? width_ : 1, h = first ? height_ : 1;
    GLFWwindow* win = glfwCreateWindow(w, h, config_.title.c_str(), monitor, share_window);
    if (!win && first && ask_stereo) {
      // No stereo framebuffer configuration on this display: a mono window.
      stereo_refused_ = "no stereo framebuffer on this display (" + glfwLastError() + ")";
      glfwWindowHint(GLFW_STEREO, GLFW_FALSE);
      win = glfwCreateWindow(w, h, config_.title.c_str(), monitor, share_window);
    } else if (win && first) {
      stereo_ = ask_stereo;
    }
    if (!win)
      return fail("glfw: cannot create a " + std::string(first ? "window" : "shared context") +
                  " (" + glfwLastError() + ")"),
             -1;
    if (first) {
      x_display_ = glfwGetX11Display();
      x_window_ = glfwGetX11Window(win);
      if (monitor) glfwGetFramebufferSize(win, &width_, &height_);
    }
    int id = next_id_++;
    contexts_[id] = {win, glfwGetGLXContext(win), false, {}};
    return id;
  }

  bool makeCurrent(int context) override {
    auto it = contexts_.find(context);
    if (it == contexts_.end())
      return fail("glfw: makeCurrent: no context " + std::to_string(context));
    // Every context draws into the visible window.
    if (!glxMakeCurrent()(x_display_, x_window_, it->second.glx))
      return fail("glfw: glXMakeCurrent(context " + std::to_string(context) +
                  ") on the window failed");
    current_ = context;
    Context& c = it->second;
    if (!c.initialised) {
      if (!gl_loaded_) {
        std::string missing;
        if (!gl_.load([this](const char* p) { return getProcAddress(p); }, &missing))
          return fail("glfw: glXGetProcAddressARB(" + missing + ") returned nothing");
        gl_loaded_ = true;
      }
      c.version = currentGlVersion(gl_);
      if (context == 0 && stereo_) {
        GLboolean granted = GL_FALSE;
        auto get_boolean =
            reinterpret_cast<void (*)(GLenum, GLboolean*)>(getProcAddress("glGetBooleanv"));
        if (get_boolean) get_boolean(GL_STEREO, &granted);
        if (!granted) {
          stereo_ = false;
          stereo_refused_ = "the window has no stereo buffers (GL_STEREO is false)";
        }
      }
      if (config_.emulate_quad_buffer && !makeStandIn(context, c)) return false;
      gl_.glViewport(0, 0, width_, height_);
      gl_.glScissor(0, 0, width_, height_);
      c.initialised = true;
    }
    return true;
  }

  void destroyContext(int context) override {
    auto it = contexts_.find(context);
    if (context == 0 || it == contexts_.end()) return;
    if (current_ == context) makeCurrent(0);
    glfwDestroyWindow(it->second.window);
    contexts_.erase(it);
  }

  bool reopenAsGles(int gles_version) override {
    auto mc = glxMakeCurrent();
    mc(x_display_, 0, nullptr);
    for (auto& [id, c] : contexts_) glfwDestroyWindow(c.window);
    contexts_.clear();
    next_id_ = 0;
    current_ = -1;
    gl_loaded_ = false;
    config_.gles_version = gles_version;
    // The stereo buffer names (GL_BACK_LEFT, ...) are desktop GL's: a GLES stream is drawn mono.
    if (quadBuffer()) stereo_refused_ = "a GLES context here has no quad-buffer stereo";
    config_.stereo = config_.emulate_quad_buffer = false;
    stereo_ = false;
    color_rb_[0] = color_rb_[1] = depth_stencil_rb_ = 0;
    return createContext(-1) == 0 && makeCurrent(0);
  }

  unsigned defaultFramebuffer() const override {
    auto it = contexts_.find(current_);
    return it == contexts_.end() ? 0u : it->second.fbo;  // 0 unless emulating
  }

  bool resize(int width, int height) override {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
      return fail("glfw: resize to " + std::to_string(width) + "x" + std::to_string(height) +
                  " is out of range");
    if (config_.fullscreen) return true;  // a full-screen wall keeps the monitor's size
    if (config_.emulate_quad_buffer && !allocateStandIn(width, height)) return false;
    GLFWwindow* win = contexts_.at(0).window;
    glfwSetWindowSize(win, width, height);
    // The window manager may take a moment (or refuse): wait briefly for the new size.
    for (int i = 0; i < 100; ++i) {
      glfwPollEvents();
      int w = 0, h = 0;
      glfwGetFramebufferSize(win, &w, &h);
      if (w == width && h == height) break;
      glfwWaitEventsTimeout(0.01);
    }
    glfwGetFramebufferSize(win, &width_, &height_);
    if (width_ != width || height_ != height)
      return fail("glfw: the window is " + std::to_string(width_) + "x" + std::to_string(height_) +
                  ", not the " + std::to_string(width) + "x" + std::to_string(height) +
                  " asked for");
    return true;
  }

  int width() const override { return width_; }
  int height() const override { return height_; }

  Image readFrame() override {
    if (quadBuffer()) return readEye(0);
    auto it = contexts_.find(current_);
    if (it == contexts_.end()) return {};
    return readFramebuffer0(gl_, it->second.version, 0, width_, height_);
  }

  Image readEye(int eye) override {
    auto it = contexts_.find(current_);
    if (it == contexts_.end()) return {};
    if (!quadBuffer()) return readFrame();
    const bool right = eye == 1;
    if (config_.emulate_quad_buffer)
      return readFramebuffer0(gl_, it->second.version, it->second.fbo, width_, height_,
                              right ? GL_COLOR_ATTACHMENT1 : GL_COLOR_ATTACHMENT0);
    return readFramebuffer0(gl_, it->second.version, 0, width_, height_,
                            right ? GL_BACK_RIGHT : GL_BACK_LEFT);
  }

  void swap() override {
    glfwSwapBuffers(contexts_.at(0).window);  // the visible window, whichever context drew
    glfwPollEvents();                         // keep the window responsive
  }

 private:
  struct Context {
    GLFWwindow* window = nullptr;  // its own (hidden for contexts other than 0)
    GLXContext glx = nullptr;
    bool initialised = false;
    GlVersion version;
    GLuint fbo = 0;  // emulate_quad_buffer: its stand-in for framebuffer 0
  };

  // emulate_quad_buffer: the context's FBO on the shared renderbuffers (made in context 0),
  // bound for drawing and reading, drawing to the left eye's attachment.
  bool makeStandIn(int context, Context& c) {
    if (c.version.es || !c.version.atLeast(3, 0))
      return fail("glfw: --emulate-quad-buffer needs desktop GL 3.0 (framebuffer objects)");
    if (context == 0 && !allocateStandIn(width_, height_)) return false;
    gl_.glGenFramebuffers(1, &c.fbo);
    gl_.glBindFramebuffer(GL_FRAMEBUFFER, c.fbo);
    gl_.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  color_rb_[0]);
    gl_.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                                  color_rb_[1]);
    gl_.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                  depth_stencil_rb_);
    GLenum status = gl_.glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      return fail("glfw: the quad-buffer stand-in framebuffer is incomplete (status 0x" +
                  hex(status) + ")");
    auto draw_buffer = reinterpret_cast<void (*)(GLenum)>(getProcAddress("glDrawBuffer"));
    if (draw_buffer) draw_buffer(GL_COLOR_ATTACHMENT0);
    gl_.glReadBuffer(GL_COLOR_ATTACHMENT0);
    return true;
  }

  // Two RGBA8 colour renderbuffers (left, right) and one depth-stencil renderbuffer of
  // width x height (a stereo visual's eyes share its depth and stencil buffer); the program's
  // renderbuffer binding is put back.
  bool allocateStandIn(int width, int height) {
    if (!color_rb_[0]) {
      gl_.glGenRenderbuffers(2, color_rb_);
      gl_.glGenRenderbuffers(1, &depth_stencil_rb_);
    }
    GLint saved = 0;
    gl_.glGetIntegerv(GL_RENDERBUFFER_BINDING, &saved);
    for (GLuint rb : color_rb_) {
      gl_.glBindRenderbuffer(GL_RENDERBUFFER, rb);
      gl_.glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    }
    gl_.glBindRenderbuffer(GL_RENDERBUFFER, depth_stencil_rb_);
    gl_.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
    gl_.glBindRenderbuffer(GL_RENDERBUFFER, GLuint(saved));
    return true;
  }

  static std::string hex(unsigned v) {
    char b[16];
    std::snprintf(b, sizeof b, "%04x", v);
    return b;
  }

  explicit GlfwDisplay(const DisplayConfig& config)
      : config_(config), width_(config.width), height_(config.height) {}

  bool fail(const std::string& message) {
    last_error_ = message;
    return false;
  }

  DisplayConfig config_;
  int width_, height_;
  ::Display* x_display_ = nullptr;
  unsigned long x_window_ = 0;
  std::map<int, Context> contexts_;
  int next_id_ = 0;
  int current_ = -1;
  GlFunctions gl_;
  bool gl_loaded_ = false;
  bool stereo_ = false;  // the window has GL_BACK_LEFT and GL_BACK_RIGHT
  GLuint color_rb_[2] = {0, 0}, depth_stencil_rb_ = 0;  // emulate_quad_buffer
};

}  // namespace

std::unique_ptr<Display> createGlfwDisplay(const DisplayConfig& config, std::string* error) {
  return GlfwDisplay::create(config, error);
}

}  // namespace glcave::slave::detail
