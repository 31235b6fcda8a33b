#include "scripts/host/host_window.h"

#include <GLFW/glfw3.h>

#include <cstring>

namespace glcave::host {

namespace {

std::string glfwError() {
  const char* what = nullptr;
  int code = glfwGetError(&what);
  return code ? std::string(what ? what : "unknown error") : "no GLFW error";
}

class HostWindow : public slave::Display {
 public:
  ~HostWindow() override {
    if (win_) glfwDestroyWindow(win_);
    glfwTerminate();
  }
  bool open(int w, int h, const std::string& title, std::string* error) {
    if (!glfwInit()) {
      *error = "glfw: cannot initialise (" + glfwError() + "; is DISPLAY set?)";
      return false;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    win_ = glfwCreateWindow(w, h, title.c_str(), nullptr, nullptr);
    if (!win_) {
      *error = "glfw: cannot open a " + std::to_string(w) + "x" + std::to_string(h) +
               " window with GL 3.3 (" + glfwError() + ")";
      return false;
    }
    glfwMakeContextCurrent(win_);
    glfwSwapInterval(0);
    glfwGetFramebufferSize(win_, &w_, &h_);
    finish_ = reinterpret_cast<void (*)()>(glfwGetProcAddress("glFinish"));
    read_ = reinterpret_cast<void (*)(int, int, int, int, unsigned, unsigned, void*)>(
        glfwGetProcAddress("glReadPixels"));
    read_buffer_ = reinterpret_cast<void (*)(unsigned)>(glfwGetProcAddress("glReadBuffer"));
    bind_fb_ =
        reinterpret_cast<void (*)(unsigned, unsigned)>(glfwGetProcAddress("glBindFramebuffer"));
    get_int_ = reinterpret_cast<void (*)(unsigned, int*)>(glfwGetProcAddress("glGetIntegerv"));
    store_ = reinterpret_cast<void (*)(unsigned, int)>(glfwGetProcAddress("glPixelStorei"));
    if (!finish_ || !read_ || !read_buffer_ || !bind_fb_ || !get_int_ || !store_) {
      *error = "glfw: the window's GL lacks glReadPixels/glBindFramebuffer";
      return false;
    }
    return true;
  }
  GLFWwindow* window() const { return win_; }

  const char* name() const override { return "glfw-host"; }
  void* getProcAddress(const char* proc) override {
    return reinterpret_cast<void*>(glfwGetProcAddress(proc));
  }
  int createContext(int) override { return -1; }
  bool makeCurrent(int context) override {
    if (context != 0) return false;
    glfwMakeContextCurrent(win_);
    return true;
  }
  void destroyContext(int) override {}
  unsigned defaultFramebuffer() const override { return 0; }
  bool resize(int, int) override { return false; }
  int width() const override { return w_; }
  int height() const override { return h_; }
  // The back buffer, before swap() (the host reads every window frame before swapping).
  Image readFrame() override {
    constexpr unsigned kReadFb = 0x8CA8, kReadFbBinding = 0x8CAA, kReadBuffer = 0x0C02,
                       kBack = 0x0405, kPackAlign = 0x0D05, kRgba = 0x1908, kUbyte = 0x1401;
    Image img;
    img.width = w_;
    img.height = h_;
    img.rgba.resize(static_cast<size_t>(w_) * static_cast<size_t>(h_) * 4);
    int fb = 0, rb = 0;
    get_int_(kReadFbBinding, &fb);
    get_int_(kReadBuffer, &rb);
    finish_();
    bind_fb_(kReadFb, 0);
    read_buffer_(kBack);
    store_(kPackAlign, 1);
    read_(0, 0, w_, h_, kRgba, kUbyte, img.rgba.data());
    store_(kPackAlign, 4);
    read_buffer_(static_cast<unsigned>(rb));
    bind_fb_(kReadFb, static_cast<unsigned>(fb));
    // GL rows are bottom-up; Image rows top-down.
    const size_t row = static_cast<size_t>(w_) * 4;
    std::vector<uint8_t> tmp(row);
    for (int y = 0; y < h_ / 2; ++y) {
      uint8_t* a = &img.rgba[static_cast<size_t>(y) * row];
      uint8_t* b = &img.rgba[static_cast<size_t>(h_ - 1 - y) * row];
      std::memcpy(tmp.data(), a, row);
      std::memcpy(a, b, row);
      std::memcpy(b, tmp.data(), row);
    }
    return img;
  }
  void swap() override {
    glfwSwapBuffers(win_);
    glfwPollEvents();  // runs the key and mouse callbacks
  }

 private:
  GLFWwindow* win_ = nullptr;
  int w_ = 0, h_ = 0;
  void (*finish_)() = nullptr;
  void (*read_)(int, int, int, int, unsigned, unsigned, void*) = nullptr;
  void (*read_buffer_)(unsigned) = nullptr;
  void (*bind_fb_)(unsigned, unsigned) = nullptr;
  void (*get_int_)(unsigned, int*) = nullptr;
  void (*store_)(unsigned, int) = nullptr;
};

}  // namespace

std::unique_ptr<slave::Display> createHostWindow(int width, int height, const std::string& title,
                                                 GLFWwindow** window, std::string* error) {
  auto w = std::make_unique<HostWindow>();
  if (!w->open(width, height, title, error)) return nullptr;
  *window = w->window();
  return w;
}

}  // namespace glcave::host
