// dlsym/dlopen interposition: programs that dlopen libGL (or libOpenGL/libGLX/libEGL) and
// dlsym GL entry points from the handle (glmark2) get the shim's wrappers. A lookup made by a
// GL library itself (libglvnd, Mesa) gets the real symbol.
#include <dlfcn.h>

#include <atomic>
#include <cstring>

#include "gl_model.h"
#include "netdriver/recorder.h"

namespace glcave::nd {
extern void* const kWrappers[gl::kCommandCount + 1];

namespace {

using DlsymFn = void* (*)(void*, const char*);
using DlopenFn = void* (*)(const char*, int);

DlsymFn realDlsymFn() {
  static DlsymFn f = [] {
    void* p = dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.34");
    if (!p) p = dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.2.5");
    return reinterpret_cast<DlsymFn>(p);
  }();
  return f;
}

DlopenFn realDlopenFn() {
  static DlopenFn f = [] {
    void* p = dlvsym(RTLD_NEXT, "dlopen", "GLIBC_2.34");
    if (!p) p = dlvsym(RTLD_NEXT, "dlopen", "GLIBC_2.2.5");
    return reinterpret_cast<DlopenFn>(p);
  }();
  return f;
}

bool isGlLibraryName(const char* path) {
  if (!path) return false;
  const char* base = std::strrchr(path, '/');
  base = base ? base + 1 : path;
  static const char* const kNames[] = {
      "libGL.so", "libGLX.so", "libOpenGL.so",     "libEGL.so",  "libGLESv2.so", "libGLESv1_CM.so",
      "libGLX_",  "libEGL_",   "libGLdispatch.so", "libgallium", "swrast_dri",   "_dri.so"};
  for (const char* n : kNames)
    if (std::strstr(base, n)) return true;
  return false;
}

// Handles that dlopen returned for GL libraries.
constexpr int kMaxHandles = 32;
std::atomic<void*> g_gl_handles[kMaxHandles];
std::atomic<int> g_gl_handle_count{0};

bool isGlHandle(void* h) {
  if (h == RTLD_DEFAULT || h == RTLD_NEXT) return true;
  int n = g_gl_handle_count.load();
  for (int i = 0; i < n && i < kMaxHandles; ++i)
    if (g_gl_handles[i].load() == h) return true;
  return false;
}

bool callerIsGlLibrary(const void* ret) {
  Dl_info info;
  if (!dladdr(ret, &info)) return false;
  return isGlLibraryName(info.dli_fname);
}

}  // namespace

void* realDlsym(void* handle, const char* name) {
  DlsymFn f = realDlsymFn();
  return f ? f(handle, name) : nullptr;
}

void* wrapperFor(const char* name) {
  if (!name || name[0] != 'g' || name[1] != 'l') return nullptr;
  if (void* w = glxWrapperFor(name)) return w;
  uint16_t id = gl::commandId(name);
  return id ? kWrappers[id] : nullptr;
}

}  // namespace glcave::nd

using namespace glcave::nd;

extern "C" __attribute__((visibility("default"))) void* dlsym(void* handle,
                                                              const char* name) noexcept {
  // (name is declared nonnull by glibc; wrapperFor checks it anyway.)
  if (isGlHandle(handle) && wrapperFor(name) && !callerIsGlLibrary(__builtin_return_address(0))) {
    return wrapperFor(name);
  }
  return realDlsym(handle, name);
}

extern "C" __attribute__((visibility("default"))) void* dlopen(const char* file,
                                                               int flags) noexcept {
  DlopenFn f = realDlopenFn();
  void* h = f ? f(file, flags) : nullptr;
  if (h && isGlLibraryName(file) && !callerIsGlLibrary(__builtin_return_address(0))) {
    bool known = isGlHandle(h);
    if (!known) {
      int i = g_gl_handle_count.fetch_add(1);
      if (i < kMaxHandles) g_gl_handles[i].store(h);
    }
  }
  return h;
}
