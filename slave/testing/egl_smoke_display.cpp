// THROWAWAY test scaffolding (not a back end): a minimal EGL pbuffer Display so that the
// replayer can be checked against master dumps before slave/display_egl.cpp is merged.
// Delete once the real back ends land. Usage:
//   glcave_replay_smoke FILE.glcs DUMPDIR [FRAMES]
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "slave/display.h"
#include "slave/replay_file.h"

namespace {

class SmokeDisplay : public glcave::slave::Display {
 public:
  bool init(int w, int h, std::string* err) {
    auto getPlatform = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    dpy_ = getPlatform ? getPlatform(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr)
                       : EGL_NO_DISPLAY;
    if (dpy_ == EGL_NO_DISPLAY || !eglInitialize(dpy_, nullptr, nullptr))
      return *err = "egl init", false;
    const EGLint attrs[] = {EGL_SURFACE_TYPE,
                            EGL_PBUFFER_BIT,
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
                            EGL_RENDERABLE_TYPE,
                            EGL_OPENGL_BIT,
                            EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(dpy_, attrs, &config_, 1, &n) || n < 1) return *err = "egl config", false;
    eglBindAPI(EGL_OPENGL_API);
    ctx_ = eglCreateContext(dpy_, config_, EGL_NO_CONTEXT, nullptr);
    if (ctx_ == EGL_NO_CONTEXT) return *err = "egl context", false;
    return resize(w, h);
  }
  const char* name() const override { return "egl-smoke"; }
  void* getProcAddress(const char* proc) override {
    return reinterpret_cast<void*>(eglGetProcAddress(proc));
  }
  int createContext(int) override { return -1; }
  bool makeCurrent(int c) override { return c == 0; }
  void destroyContext(int) override {}
  bool resize(int w, int h) override {
    if (surf_ != EGL_NO_SURFACE) eglDestroySurface(dpy_, surf_);
    const EGLint a[] = {EGL_WIDTH, w, EGL_HEIGHT, h, EGL_NONE};
    surf_ = eglCreatePbufferSurface(dpy_, config_, a);
    w_ = w;
    h_ = h;
    return surf_ != EGL_NO_SURFACE && eglMakeCurrent(dpy_, surf_, surf_, ctx_);
  }
  int width() const override { return w_; }
  int height() const override { return h_; }
  glcave::slave::Image readFrame() override {
    using ReadPixels = void (*)(int, int, int, int, unsigned, unsigned, void*);
    using PixelStorei = void (*)(unsigned, int);
    using ReadBuffer = void (*)(unsigned);
    auto rp = reinterpret_cast<ReadPixels>(getProcAddress("glReadPixels"));
    auto ps = reinterpret_cast<PixelStorei>(getProcAddress("glPixelStorei"));
    auto rb = reinterpret_cast<ReadBuffer>(getProcAddress("glReadBuffer"));
    glcave::slave::Image img;
    img.width = w_;
    img.height = h_;
    std::vector<uint8_t> px(static_cast<size_t>(w_) * h_ * 4);
    ps(0x0D05, 1);
    rb(0x0405);  // GL_BACK (the pbuffer's only buffer)
    rp(0, 0, w_, h_, 0x1908, 0x1401, px.data());
    img.rgba.resize(px.size());
    size_t row = static_cast<size_t>(w_) * 4;
    for (int y = 0; y < h_; ++y)
      std::copy(px.begin() + static_cast<long>((h_ - 1 - y) * row),
                px.begin() + static_cast<long>((h_ - y) * row),
                img.rgba.begin() + static_cast<long>(y * row));
    return img;
  }
  void swap() override { eglSwapBuffers(dpy_, surf_); }

 private:
  EGLDisplay dpy_ = EGL_NO_DISPLAY;
  EGLConfig config_ = nullptr;
  EGLContext ctx_ = EGL_NO_CONTEXT;
  EGLSurface surf_ = EGL_NO_SURFACE;
  int w_ = 0, h_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3)
    return std::fprintf(stderr, "usage: glcave_replay_smoke FILE.glcs DUMPDIR [FRAMES]\n"), 2;
  SmokeDisplay d;
  std::string err;
  if (!d.init(300, 300, &err)) return std::fprintf(stderr, "smoke: %s\n", err.c_str()), 1;
  glcave::replay::FileReplayOptions opt;
  opt.dump_dir = argv[2];
  if (argc > 3) opt.max_frames = std::strtoull(argv[3], nullptr, 10);
  glcave::replay::FileReplayReport rep;
  if (!glcave::replay::replayGlcsFile(argv[1], d, opt, &rep, &err))
    return std::fprintf(stderr, "smoke: %s\n", err.c_str()), 1;
  std::printf("replayed %llu frames (%llu failed), %llu records\n",
              static_cast<unsigned long long>(rep.frames),
              static_cast<unsigned long long>(rep.frames_failed),
              static_cast<unsigned long long>(rep.commands));
  return rep.frames_failed ? 1 : 0;
}
