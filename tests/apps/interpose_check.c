/* Interposition check in the manner of VirtualGL's procAddrTest: run under
 * LD_PRELOAD=libglcave_netdriver.so with an X display, it checks that every way a program
 * reaches a GL/GLX entry point gives the shim's wrapper:
 *   1. the symbol the program is linked against (&glClear, resolved through libGL.so.1),
 *   2. dlsym(RTLD_DEFAULT, name),
 *   3. dlsym(dlopen("libGL.so.1"), name) (glmark2, Quake 3),
 *   4. glXGetProcAddress(name) and glXGetProcAddressARB(name),
 *   and for the EGL wrappers (and two GL names) dlsym on dlopen("libEGL.so.1"),
 *   dlsym(RTLD_DEFAULT) and that handle's eglGetProcAddress,
 * where "the wrapper" is dlsym on a dlopen of the shim itself. Then it makes a context and
 * draws one frame through pointers from each path, and looks up names the shim does not wrap.
 *
 * usage: interpose_check SHIM.so [NAMES_FILE]
 *   NAMES_FILE: one name per line (the gl and glX symbols the shim exports); all are checked
 *   through paths 2-4. Without it only the built-in list below is checked.
 * Exit: 0 all equal, 1 a mismatch, 2 usage or setup error, 77 no X display (skip). */
#define _GNU_SOURCE 1 /* dladdr */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*Fn)(void);
typedef Fn (*GetProcFn)(const GLubyte*);

/* Function pointer -> object pointer without an ISO C cast between the two. */
static void* addr(Fn f) {
  void* p;
  memcpy(&p, &f, sizeof p);
  return p;
}
static Fn fn(void* p) {
  Fn f;
  memcpy(&f, &p, sizeof f);
  return f;
}

/* The names of the built-in list with the address the program's own link gives them. */
struct Linked {
  const char* name;
  Fn linked;
};
static const struct Linked kLinked[] = {
    {"glClear", (Fn)&glClear},
    {"glClearColor", (Fn)&glClearColor},
    {"glBegin", (Fn)&glBegin},
    {"glEnd", (Fn)&glEnd},
    {"glVertex3f", (Fn)&glVertex3f},
    {"glVertex3fv", (Fn)&glVertex3fv},
    {"glLightfv", (Fn)&glLightfv},
    {"glCallList", (Fn)&glCallList},
    {"glNewList", (Fn)&glNewList},
    {"glDrawArrays", (Fn)&glDrawArrays},
    {"glDrawElements", (Fn)&glDrawElements},
    {"glBindTexture", (Fn)&glBindTexture},
    {"glTexImage2D", (Fn)&glTexImage2D},
    {"glGenBuffers", (Fn)&glGenBuffers},
    {"glBufferData", (Fn)&glBufferData},
    {"glMapBufferRange", (Fn)&glMapBufferRange},
    {"glUseProgram", (Fn)&glUseProgram},
    {"glShaderSource", (Fn)&glShaderSource},
    {"glUniform4fv", (Fn)&glUniform4fv},
    {"glGetError", (Fn)&glGetError},
    {"glGetIntegerv", (Fn)&glGetIntegerv},
    {"glXCreateContext", (Fn)&glXCreateContext},
    {"glXCreateNewContext", (Fn)&glXCreateNewContext},
    {"glXMakeCurrent", (Fn)&glXMakeCurrent},
    {"glXMakeContextCurrent", (Fn)&glXMakeContextCurrent},
    {"glXDestroyContext", (Fn)&glXDestroyContext},
    {"glXSwapBuffers", (Fn)&glXSwapBuffers},
    {"glXGetProcAddress", (Fn)&glXGetProcAddress},
    {"glXGetProcAddressARB", (Fn)&glXGetProcAddressARB},
};
enum { kLinkedCount = sizeof kLinked / sizeof kLinked[0] };

static void* g_shim;    /* dlopen of the shim itself */
static void* g_libgl;   /* dlopen("libGL.so.1") */
static GetProcFn g_gpa; /* glXGetProcAddress as the program sees it */
static GetProcFn g_gpa_arb;

/* Counts per path, for the summary. */
enum { kPathDefault, kPathHandle, kPathSplitHandle, kPathSelf, kPathGpa, kPathGpaArb, kPathCount };
static const char* const kPathNames[kPathCount] = {
    "dlsym(RTLD_DEFAULT)",     "dlsym(dlopen(\"libGL.so.1\"))",
    "dlsym(libOpenGL/libGLX)", "dlsym(dlopen(NULL))",
    "glXGetProcAddress",       "glXGetProcAddressARB"};
static void* g_libopengl; /* dlopen("libOpenGL.so.0"), for gl* names (NULL: not installed) */
static void* g_libglx;    /* dlopen("libGLX.so.0"), for glX* names */
static void* g_self;      /* dlopen(NULL): the program's global scope */
static int g_checked[kPathCount], g_equal[kPathCount];
static int g_failures;
static int g_shown;

static void mismatch(const char* name, const char* path, void* got, void* want) {
  ++g_failures;
  if (g_shown++ < 40)
    printf("FAIL %s via %s: %p, the shim's wrapper is %p\n", name, path, got, want);
}

/* Checks one name through paths 2-4; returns the wrapper (NULL: the shim lacks it). */
static void* checkName(const char* name, int verbose) {
  void* want = dlsym(g_shim, name);
  if (!want) {
    ++g_failures;
    printf("FAIL %s: the shim does not export it\n", name);
    return NULL;
  }
  void* got[kPathCount];
  got[kPathDefault] = dlsym(RTLD_DEFAULT, name);
  got[kPathHandle] = dlsym(g_libgl, name);
  void* split = strncmp(name, "glX", 3) == 0 ? g_libglx : g_libopengl;
  got[kPathSplitHandle] = split ? dlsym(split, name) : want;
  got[kPathSelf] = dlsym(g_self, name);
  got[kPathGpa] = addr(g_gpa((const GLubyte*)name));
  got[kPathGpaArb] = addr(g_gpa_arb((const GLubyte*)name));
  for (int i = 0; i < kPathCount; ++i) {
    ++g_checked[i];
    if (got[i] == want)
      ++g_equal[i];
    else
      mismatch(name, kPathNames[i], got[i], want);
  }
  if (verbose) {
    printf("%-22s wrapper %p:", name, want);
    for (int i = 0; i < kPathCount; ++i) printf(" %s", got[i] == want ? "ok" : "DIFF");
    printf("\n");
  }
  return want;
}

static int checkNamesFile(const char* path) {
  FILE* f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "interpose_check: cannot read %s\n", path);
    return -1;
  }
  char line[256];
  int n = 0;
  while (fgets(line, sizeof line, f)) {
    line[strcspn(line, "\r\n")] = 0;
    if (strncmp(line, "gl", 2) != 0) continue; /* egl*, dl*: not GL entry points */
    checkName(line, 0);
    ++n;
  }
  fclose(f);
  return n;
}

/* A context and one frame drawn through pointers from every path: the wrappers forward. */
static int drawOneFrame(Display* dpy) {
  int attrs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attrs);
  if (!vi) {
    printf("FAIL draw: no double-buffered RGBA visual\n");
    return 0;
  }
  XSetWindowAttributes swa;
  memset(&swa, 0, sizeof swa);
  swa.colormap = XCreateColormap(dpy, RootWindow(dpy, vi->screen), vi->visual, AllocNone);
  Window win = XCreateWindow(dpy, RootWindow(dpy, vi->screen), 0, 0, 64, 64, 0, vi->depth,
                             InputOutput, vi->visual, CWColormap, &swa);
  typedef GLXContext (*CreateFn)(Display*, XVisualInfo*, GLXContext, Bool);
  typedef Bool (*MakeCurrentFn)(Display*, GLXDrawable, GLXContext);
  typedef void (*ClearColorFn)(GLfloat, GLfloat, GLfloat, GLfloat);
  typedef void (*ClearFn)(GLbitfield);
  typedef void (*ReadPixelsFn)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*);
  CreateFn create = (CreateFn)g_gpa((const GLubyte*)"glXCreateContext");
  MakeCurrentFn make = (MakeCurrentFn)fn(dlsym(g_libgl, "glXMakeCurrent"));
  ClearColorFn clear_color = (ClearColorFn)fn(dlsym(RTLD_DEFAULT, "glClearColor"));
  ClearFn clear = (ClearFn)g_gpa_arb((const GLubyte*)"glClear");
  ReadPixelsFn read_pixels = (ReadPixelsFn)fn(dlsym(g_libgl, "glReadPixels"));
  GLXContext ctx = create ? create(dpy, vi, NULL, True) : NULL;
  int ok = ctx && make && make(dpy, win, ctx);
  unsigned char px[4] = {0, 0, 0, 0};
  if (ok && clear_color && clear && read_pixels) {
    clear_color(1.0f, 0.0f, 1.0f, 1.0f);
    clear(GL_COLOR_BUFFER_BIT);
    glFinish();
    read_pixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
    glXSwapBuffers(dpy, win);
    ok = glGetError() == GL_NO_ERROR && px[0] == 255 && px[1] == 0 && px[2] == 255;
  } else {
    ok = 0;
  }
  printf(
      "%s draw: context through glXGetProcAddress, MakeCurrent through the libGL handle, "
      "glClear through glXGetProcAddressARB: pixel %u,%u,%u (want 255,0,255)\n",
      ok ? "ok  " : "FAIL", px[0], px[1], px[2]);
  if (ctx) {
    glXMakeCurrent(dpy, None, NULL);
    glXDestroyContext(dpy, ctx);
  }
  XDestroyWindow(dpy, win);
  XFree(vi);
  return ok;
}

/* EGL: every EGL wrapper and a GL name through dlsym(dlopen("libEGL.so.1")),
 * dlsym(RTLD_DEFAULT) and the EGL handle's eglGetProcAddress give the shim's own symbol. */
static int checkEgl(void) {
  void* egl = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!egl) {
    printf("not covered: eglGetProcAddress (libEGL.so.1 is not installed: %s)\n", dlerror());
    return 1;
  }
  typedef Fn (*EglGetProcFn)(const char*);
  EglGetProcFn egpa = (EglGetProcFn)fn(dlsym(egl, "eglGetProcAddress"));
  const char* const kNames[] = {"eglGetProcAddress", "eglCreateContext", "eglMakeCurrent",
                                "eglDestroyContext", "eglSwapBuffers",   "glClear",
                                "glDrawArrays"};
  int n = (int)(sizeof kNames / sizeof kNames[0]), equal = 0, bad = 0;
  for (int i = 0; i < n; ++i) {
    const char* name = kNames[i];
    void* want = dlsym(g_shim, name);
    void* by_handle = dlsym(egl, name);
    void* by_default = dlsym(RTLD_DEFAULT, name);
    void* by_gpa = egpa ? addr(egpa(name)) : NULL;
    if (want && by_handle == want && by_default == want && by_gpa == want) {
      ++equal;
    } else {
      printf(
          "FAIL %-20s shim %p, dlsym(libEGL) %p, dlsym(RTLD_DEFAULT) %p, "
          "eglGetProcAddress %p\n",
          name, want, by_handle, by_default, by_gpa);
      ++bad;
    }
  }
  printf(
      "EGL: dlsym(libEGL.so.1), dlsym(RTLD_DEFAULT), eglGetProcAddress: %d/%d give the "
      "wrapper\n",
      equal, n);
  return bad == 0;
}

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    fprintf(stderr, "usage: interpose_check SHIM.so [NAMES_FILE]\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IOLBF, 0);
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    printf("SKIP: cannot open the X display \"%s\"\n", getenv("DISPLAY") ? getenv("DISPLAY") : "");
    return 77;
  }
  g_shim = dlopen(argv[1], RTLD_NOW | RTLD_NOLOAD);
  if (!g_shim) {
    fprintf(stderr, "interpose_check: %s is not loaded (run under LD_PRELOAD=%s)\n", argv[1],
            argv[1]);
    return 2;
  }
  g_libgl = dlopen("libGL.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!g_libgl) {
    fprintf(stderr, "interpose_check: dlopen(libGL.so.1): %s\n", dlerror());
    return 2;
  }
  g_libopengl = dlopen("libOpenGL.so.0", RTLD_NOW | RTLD_LOCAL);
  g_libglx = dlopen("libGLX.so.0", RTLD_NOW | RTLD_LOCAL);
  g_self = dlopen(NULL, RTLD_NOW);
  printf("paths: the program's link, ");
  for (int i = 0; i < kPathCount; ++i)
    printf("%s%s", kPathNames[i], i + 1 < kPathCount ? ", " : "\n");
  if (!g_libopengl || !g_libglx)
    printf("note: libOpenGL.so.0 or libGLX.so.0 missing: that path is not checked\n");
  g_gpa = (GetProcFn)fn(dlsym(g_libgl, "glXGetProcAddress"));
  g_gpa_arb = (GetProcFn)fn(dlsym(g_libgl, "glXGetProcAddressARB"));
  if (!g_gpa || !g_gpa_arb) {
    fprintf(stderr, "interpose_check: libGL.so.1 has no glXGetProcAddress(ARB)\n");
    return 2;
  }

  /* Path 1 (the program's own link) and paths 2-4 for the built-in list. */
  int linked_equal = 0;
  for (int i = 0; i < kLinkedCount; ++i) {
    void* want = checkName(kLinked[i].name, 1);
    if (want && addr(kLinked[i].linked) == want)
      ++linked_equal;
    else
      mismatch(kLinked[i].name, "the program's link", addr(kLinked[i].linked), want);
  }
  printf("linked symbols (&glClear ...): %d/%d give the wrapper\n", linked_equal, kLinkedCount);

  if (argc == 3) {
    int n = checkNamesFile(argv[2]);
    if (n < 0) return 2;
    printf("exported names from %s: %d checked\n", argv[2], n);
  }
  for (int i = 0; i < kPathCount; ++i)
    printf("%-28s %d/%d give the wrapper\n", kPathNames[i], g_equal[i], g_checked[i]);

  /* Names the shim does not wrap: glXGetProcAddress hands out what the real libGL gives
   * (docs/netdriver-interposition.md), never a wrapper, and a gl* name is reported on
   * stderr once ("... is not intercepted"); the test script checks that line. */
  const char* const kUnwrapped[] = {"glXSwapIntervalMESA", "glEGLImageTargetTexture2DOES",
                                    "glcaveNoSuchFunction"};
  for (size_t i = 0; i < sizeof kUnwrapped / sizeof kUnwrapped[0]; ++i) {
    const char* name = kUnwrapped[i];
    void* shim_sym = dlsym(g_shim, name);
    void* got = addr(g_gpa((const GLubyte*)name));
    Dl_info info;
    const char* from = got && dladdr(got, &info) && info.dli_fname ? info.dli_fname : "nowhere";
    int ok = shim_sym == NULL && strstr(from, "glcave") == NULL;
    printf("%s unwrapped %-22s shim exports %s; glXGetProcAddress gives %p from %s\n",
           ok ? "ok  " : "FAIL", name, shim_sym ? "it" : "nothing", got, from);
    if (!ok) ++g_failures;
  }
  if (g_gpa(NULL) != NULL) {
    printf("FAIL glXGetProcAddress(NULL) is not NULL\n");
    ++g_failures;
  }

  if (!checkEgl()) ++g_failures;

  if (!drawOneFrame(dpy)) ++g_failures;
  XCloseDisplay(dpy);
  printf("%s: %d failure(s)\n", g_failures ? "FAIL" : "PASS", g_failures);
  return g_failures ? 1 : 0;
}
