/* A second LD_PRELOAD interposer, as Steam's overlay or a launcher adds: it wraps
 * XOpenDisplay and finds the real one with dlsym(RTLD_NEXT). Preloaded after the shim, that
 * lookup goes through the shim's dlsym, which must resolve RTLD_NEXT relative to this
 * library (not to the shim), or XOpenDisplay finds itself and recurses forever. */
#define _GNU_SOURCE 1
#include <X11/Xlib.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

Display* XOpenDisplay(const char* name) {
  static int depth;
  typedef Display* (*OpenFn)(const char*);
  OpenFn next;
  void* p = dlsym(RTLD_NEXT, "XOpenDisplay");
  *(void**)&next = p;
  if (!next || depth > 0) {
    fprintf(stderr, "second_interposer: dlsym(RTLD_NEXT, XOpenDisplay) gave %s\n",
            next ? "this wrapper back" : "nothing");
    exit(3);
  }
  ++depth;
  Display* d = next(name);
  --depth;
  fprintf(stderr, "second_interposer: XOpenDisplay reached libX11 through RTLD_NEXT\n");
  return d;
}
