// dlsym/dlopen interposition: programs that dlopen libGL (or libOpenGL/libGLX/libEGL) and
// dlsym GL entry points from the handle (glmark2) get the shim's wrappers. A lookup made by a
// GL library itself (libglvnd, Mesa) gets the real symbol.
#include <dlfcn.h>
#include <link.h>

#include <atomic>
#include <cstring>

#include "gl_model.h"
#include "netdriver/recorder.h"

namespace glcave::nd {
extern void* const kWrappers[gl::kCommandCount + 1];
extern void* const kExtWrappers[gl::kExtCount + 1];

// The sanitizer runtimes (the ASan build of the shim, preloaded after libasan) resolve their
// interceptors with dlsym(RTLD_NEXT, ...) while they initialise, before their shadow memory
// exists: everything on the path of a dlsym that is not a GL lookup must be uninstrumented.
#define GLCAVE_UNSANITIZED __attribute__((no_sanitize("address", "undefined")))

namespace {

using DlsymFn = void* (*)(void*, const char*);
using DlopenFn = void* (*)(const char*, int);

// Cached in plain pointers read and written with the __atomic builtins (expanded in place,
// so nothing instrumented is called), not in function-local statics: a static's guard
// (__cxa_guard_acquire) is intercepted by ThreadSanitizer, which calls dlsym while it
// initialises, before it can serve the guard. Two threads may both look up: same answer.
DlsymFn g_real_dlsym = nullptr;
DlopenFn g_real_dlopen = nullptr;

GLCAVE_UNSANITIZED DlsymFn realDlsymFn() {
  DlsymFn f = __atomic_load_n(&g_real_dlsym, __ATOMIC_ACQUIRE);
  if (f) return f;
  void* p = dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.34");
  if (!p) p = dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.2.5");
  f = reinterpret_cast<DlsymFn>(p);
  __atomic_store_n(&g_real_dlsym, f, __ATOMIC_RELEASE);
  return f;
}

GLCAVE_UNSANITIZED DlopenFn realDlopenFn() {
  DlopenFn f = __atomic_load_n(&g_real_dlopen, __ATOMIC_ACQUIRE);
  if (f) return f;
  void* p = dlvsym(RTLD_NEXT, "dlopen", "GLIBC_2.34");
  if (!p) p = dlvsym(RTLD_NEXT, "dlopen", "GLIBC_2.2.5");
  f = reinterpret_cast<DlopenFn>(p);
  __atomic_store_n(&g_real_dlopen, f, __ATOMIC_RELEASE);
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

// dlsym(RTLD_NEXT, name) as the caller meant it. glibc resolves RTLD_NEXT relative to the
// object that called dlsym, which here is the shim: a second interposer preloaded after the
// shim would get its own symbol back and recurse forever. So search the objects after the
// caller's in load order, taking a symbol only from the object that defines it.
GLCAVE_UNSANITIZED void* nextSymbol(const void* caller, const char* name) {
  Dl_info info;
  link_map* self = nullptr;
  if (!dladdr1(caller, &info, reinterpret_cast<void**>(&self), RTLD_DL_LINKMAP) || !self)
    return realDlsymFn() ? realDlsymFn()(RTLD_NEXT, name) : nullptr;
  DlsymFn real = realDlsymFn();
  if (!real) return nullptr;
  DlopenFn open = realDlopenFn();
  for (link_map* l = self->l_next; l; l = l->l_next) {
    // A handle by name (RTLD_NOLOAD: only an object already loaded); link maps that are not
    // dlopen-able, as the vDSO's, are skipped.
    if (!open || !l->l_name || !l->l_name[0]) continue;
    void* h = open(l->l_name, RTLD_LAZY | RTLD_NOLOAD);
    if (!h) continue;
    void* p = real(h, name);
    dlclose(h);
    if (!p) continue;
    // Only a symbol defined by this object (a handle also searches its dependencies). An
    // address in no object, as a TLS variable's, cannot be attributed: take it.
    link_map* owner = nullptr;
    if (!dladdr1(p, &info, reinterpret_cast<void**>(&owner), RTLD_DL_LINKMAP) || owner == l)
      return p;
  }
  return nullptr;
}

void* sanitizerDlopen(const char* file, int flags);

// Whether `name` can have a wrapper ("gl..." or "egl..."; wrapperFor's first test), without
// touching anything instrumented.
GLCAVE_UNSANITIZED bool mayHaveWrapper(const char* name) {
  return name && ((name[0] == 'g' && name[1] == 'l') ||
                  (name[0] == 'e' && name[1] == 'g' && name[2] == 'l'));
}

// (No libc string functions here: while a runtime initialises, its interceptors of them are
// not ready.)
GLCAVE_UNSANITIZED bool startsWith(const char* s, const char* prefix) {
  while (*prefix)
    if (*s++ != *prefix++) return false;
  return true;
}

// A lookup by a sanitizer runtime (libasan's interceptors, resolved while it initialises):
// it comes before the shim in load order, so its next definition is the shim's own for what
// the shim defines (dlopen, which they intercept; they leave dlsym alone) and plain
// dlsym(RTLD_NEXT) from here for the rest, without the dlopen/dlclose of nextSymbol, which it
// intercepts.
GLCAVE_UNSANITIZED bool callerIsSanitizerRuntime(const void* caller) {
  Dl_info info;
  if (!dladdr(caller, &info) || !info.dli_fname) return false;
  const char* base = info.dli_fname;
  for (const char* p = info.dli_fname; *p; ++p)
    if (*p == '/') base = p + 1;
  return startsWith(base, "libasan.so") || startsWith(base, "libubsan.so") ||
         startsWith(base, "liblsan.so") || startsWith(base, "libtsan.so");
}

}  // namespace

GLCAVE_UNSANITIZED void* realDlsym(void* handle, const char* name) {
  DlsymFn f = realDlsymFn();
  return f ? f(handle, name) : nullptr;
}

void* wrapperFor(const char* name) {
  if (!mayHaveWrapper(name)) return nullptr;
  if (name[0] == 'e') return eglWrapperFor(name);
  if (std::strcmp(name, "glcaveCameraMatrices") == 0)
    return reinterpret_cast<void*>(&cameraMatrices);
  if (void* w = glxWrapperFor(name)) return w;
  if (uint16_t id = gl::commandId(name)) return kWrappers[id];
  uint16_t ext = gl::extCommandIndex(name);
  return ext ? kExtWrappers[ext] : nullptr;
}

}  // namespace glcave::nd

using namespace glcave::nd;

extern "C" __attribute__((visibility("default"))) GLCAVE_UNSANITIZED void* dlsym(
    void* handle, const char* name) noexcept {
  // (name is declared nonnull by glibc; wrapperFor checks it anyway.)
  const void* caller = __builtin_return_address(0);
  if (callerIsSanitizerRuntime(caller)) {
    if (handle == RTLD_NEXT && startsWith(name, "dlopen") && name[6] == 0)
      return reinterpret_cast<void*>(&sanitizerDlopen);
    return realDlsym(handle, name);
  }
  if (isGlHandle(handle))
    if (void* w = wrapperFor(name); w && !callerIsGlLibrary(caller)) return w;
  if (handle == RTLD_NEXT) return nextSymbol(caller, name);
  return realDlsym(handle, name);
}

namespace glcave::nd {
namespace {
// dlopen's work, for the exported dlopen and for a sanitizer runtime's REAL(dlopen) (which
// must not be the exported symbol: that resolves to the runtime's own interceptor first).
void* shimDlopen(const char* file, int flags, const void* caller) {
  DlopenFn f = realDlopenFn();
  void* h = f ? f(file, flags) : nullptr;
  if (h && isGlLibraryName(file) && !callerIsGlLibrary(caller)) {
    bool known = isGlHandle(h);
    if (!known) {
      int i = g_gl_handle_count.fetch_add(1);
      if (i < kMaxHandles) g_gl_handles[i].store(h);
    }
  }
  return h;
}

void* sanitizerDlopen(const char* file, int flags) {
  return shimDlopen(file, flags, __builtin_return_address(0));
}
}  // namespace
}  // namespace glcave::nd

extern "C" __attribute__((visibility("default"))) void* dlopen(const char* file,
                                                               int flags) noexcept {
  return shimDlopen(file, flags, __builtin_return_address(0));
}
