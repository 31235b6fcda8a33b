// gl_threads: a GL program with three threads recording at once (issue 3: several threads
// calling GL), for tests/e2e/gl_threads.sh. Two worker threads each render, every frame, into
// a texture of their own through a framebuffer object of a context of their own (C1, C2, both
// sharing the main context's textures): QUADS small quads in immediate mode (glColor4f and
// glVertex2f: the shim's small-call path) and every third frame a 64x64 upload (a bulk
// field). The contexts change threads every frame (worker 0 takes C1 on even frames and C2 on
// odd ones), so MakeCurrent moves a context from one thread to the other; each worker
// releases its context after glFinish. The main thread, meanwhile idle, then draws both
// textures into its 64x64 GLX window (context C0) and swaps. With the default QUADS the two
// workers record about 2 MB a frame, past the 1 MiB batch threshold, so frames are also sent
// mid-frame.
//
//   gl_threads [FRAMES (30)] [QUADS (6000)] [serial]
//   serial: the main thread makes the workers' calls itself, one context after the other.
//
// Exit 0 after FRAMES swaps, 2 on a bad argument, 1 when GL lacks what it needs or glGetError
// reports an error.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "glx_window.h"

namespace {

constexpr int kSize = 64;
Display* g_dpy = nullptr;
Window g_win = 0;
GLXContext g_ctx[3] = {nullptr, nullptr, nullptr};  // C0 (main), C1, C2
GLXPbuffer g_pbuf[2] = {0, 0};                      // one per worker thread
GLuint g_tex[2] = {0, 0};                           // T1 (C1 draws it), T2 (C2)
GLuint g_fbo[2] = {0, 0};                           // C1's and C2's (framebuffers are per context)
int g_quads = 6000;
bool g_serial = false;  // "serial": the main thread does the workers' part itself, in turn

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "gl_threads: %s\n", what);
  std::exit(1);
}

void checkGl(const char* where, int frame) {
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    std::fprintf(stderr, "gl_threads: GL error 0x%04X in %s, frame %d\n", e, where, frame);
    std::exit(1);
  }
}

// Frame handshake: the main thread sets `go` to the frame number, the workers count `done`.
std::mutex g_mu;
std::condition_variable g_cv;
int g_go = -1, g_done = 0;
bool g_quit = false;

// What context `k` (0: C1, 1: C2) draws into its texture in frame `f`.
void drawInto(int k, int f) {
  if (!g_fbo[k]) {
    glGenFramebuffers(1, &g_fbo[k]);
    glBindFramebuffer(GL_FRAMEBUFFER, g_fbo[k]);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g_tex[k], 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      die("the texture framebuffer is not complete");
  }
  glBindFramebuffer(GL_FRAMEBUFFER, g_fbo[k]);
  glViewport(0, 0, kSize, kSize);
  glDisable(GL_TEXTURE_2D);
  if (f % 3 == 0) {  // a bulk upload: 16 KiB from client memory
    std::vector<unsigned char> px(size_t{kSize} * kSize * 4);
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        unsigned char* p = &px[(size_t{static_cast<unsigned>(y)} * kSize + x) * 4];
        p[0] = static_cast<unsigned char>(x * 4 + f);
        p[1] = static_cast<unsigned char>(y * 4 + 40 * k);
        p[2] = static_cast<unsigned char>((x ^ y) * 3);
        p[3] = 255;
      }
    glBindTexture(GL_TEXTURE_2D, g_tex[k]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, kSize, kSize, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
    glBindTexture(GL_TEXTURE_2D, 0);
  } else {
    glClearColor(0.1f * static_cast<float>(k), 0.02f * static_cast<float>(f % 40), 0.3f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  // Small quads on a grid that moves with the frame; each a colour of its own.
  glBegin(GL_QUADS);
  for (int i = 0; i < g_quads; ++i) {
    int cell = (i * 7 + f * 13 + k * 5) % 1024;
    float x = -1.0f + static_cast<float>(cell % 32) / 16.0f;
    float y = -1.0f + static_cast<float>(cell / 32) / 16.0f;
    float s = 0.03f + 0.0001f * static_cast<float>(i % 50);
    glColor4f(static_cast<float>(i % 17) / 16.0f, static_cast<float>((i + f) % 13) / 12.0f,
              static_cast<float>(k), 1.0f);
    glVertex2f(x, y);
    glVertex2f(x + s, y);
    glVertex2f(x + s, y + s);
    glVertex2f(x, y + s);
  }
  glEnd();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void worker(int w, int frames) {
  for (int f = 0; f < frames; ++f) {
    {
      std::unique_lock<std::mutex> lock(g_mu);
      g_cv.wait(lock, [&] { return g_go >= f || g_quit; });
      if (g_quit) return;
    }
    int k = (f % 2 == 0) ? w : 1 - w;  // the context (and texture) this thread has this frame
    if (!glXMakeContextCurrent(g_dpy, g_pbuf[w], g_pbuf[w], g_ctx[1 + k]))
      die("a worker cannot make its context current");
    drawInto(k, f);
    checkGl("a worker", f);
    glFinish();                                         // the main thread samples the texture next
    glXMakeContextCurrent(g_dpy, None, None, nullptr);  // the other worker takes it next frame
    {
      std::lock_guard<std::mutex> lock(g_mu);
      ++g_done;
    }
    g_cv.notify_all();
  }
}

}  // namespace

int main(int argc, char** argv) {
  int frames = argc > 1 ? std::atoi(argv[1]) : 30;
  if (argc > 2) g_quads = std::atoi(argv[2]);
  g_serial = argc > 3 && std::string(argv[3]) == "serial";
  if (frames <= 0 || g_quads <= 0) {
    std::fprintf(stderr, "usage: gl_threads [FRAMES > 0] [QUADS > 0]\n");
    return 2;
  }
  if (!XInitThreads()) die("XInitThreads failed");
  const glx_window::Opened win = glx_window::open("gl_threads", kSize, false, true);
  g_dpy = win.dpy;
  g_win = win.win;
  g_ctx[0] = glXCreateNewContext(g_dpy, win.cfg, GLX_RGBA_TYPE, nullptr, True);
  if (!g_ctx[0]) die("cannot create a GL context");
  for (int i = 1; i <= 2; ++i) {
    g_ctx[i] = glXCreateNewContext(g_dpy, win.cfg, GLX_RGBA_TYPE, g_ctx[0], True);
    if (!g_ctx[i]) die("cannot create a sharing context");
  }
  const int pb_attrs[] = {GLX_PBUFFER_WIDTH, kSize, GLX_PBUFFER_HEIGHT, kSize, None};
  for (auto& p : g_pbuf) {
    p = glXCreatePbuffer(g_dpy, win.cfg, pb_attrs);
    if (!p) die("cannot create a pbuffer");
  }
  glXMakeCurrent(g_dpy, g_win, g_ctx[0]);
  glGenTextures(2, g_tex);
  for (GLuint t : g_tex) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kSize, kSize, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  }
  glBindTexture(GL_TEXTURE_2D, 0);
  glFinish();  // the textures exist before the workers' contexts use them
  checkGl("setup", 0);

  std::vector<std::thread> workers;
  if (!g_serial)
    for (int w = 0; w < 2; ++w) workers.emplace_back(worker, w, frames);
  for (int f = 0; f < frames; ++f) {
    if (g_serial) {  // the same GL calls, one thread: the workers' contexts in turn
      for (int w = 0; w < 2; ++w) {
        int k = (f % 2 == 0) ? w : 1 - w;
        glXMakeContextCurrent(g_dpy, g_pbuf[w], g_pbuf[w], g_ctx[1 + k]);
        drawInto(k, f);
        glFinish();
      }
      glXMakeCurrent(g_dpy, g_win, g_ctx[0]);
    } else {
      std::unique_lock<std::mutex> lock(g_mu);
      g_go = f;
      g_cv.notify_all();
      g_cv.wait(lock, [&] { return g_done == 2 * (f + 1); });
    }
    glViewport(0, 0, kSize, kSize);
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_TEXTURE_2D);
    glColor4f(1.0f, 1.0f, 1.0f, 1.0f);
    for (int k = 0; k < 2; ++k) {  // T1 on the left, T2 on the right
      glBindTexture(GL_TEXTURE_2D, g_tex[k]);
      float x0 = k == 0 ? -1.0f : 0.0f;
      glBegin(GL_QUADS);
      glTexCoord2f(0.0f, 0.0f);
      glVertex2f(x0, -1.0f);
      glTexCoord2f(1.0f, 0.0f);
      glVertex2f(x0 + 1.0f, -1.0f);
      glTexCoord2f(1.0f, 1.0f);
      glVertex2f(x0 + 1.0f, 1.0f);
      glTexCoord2f(0.0f, 1.0f);
      glVertex2f(x0, 1.0f);
      glEnd();
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    glDisable(GL_TEXTURE_2D);
    checkGl("the main thread", f);
    glXSwapBuffers(g_dpy, g_win);
  }
  {
    std::lock_guard<std::mutex> lock(g_mu);
    g_quit = true;
  }
  g_cv.notify_all();
  for (auto& t : workers) t.join();
  glXMakeCurrent(g_dpy, None, nullptr);
  for (auto& p : g_pbuf) glXDestroyPbuffer(g_dpy, p);
  for (int i = 2; i >= 0; --i) glXDestroyContext(g_dpy, g_ctx[i]);
  XDestroyWindow(g_dpy, g_win);
  XCloseDisplay(g_dpy);
  return 0;
}
