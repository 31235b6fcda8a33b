/* cave_lines_glsl: cave_lines (the seam test's scene) drawn with a GLSL program instead of the
 * fixed-function pipeline, so the walls must find the program's camera in its uniforms:
 *   cave_lines_glsl proj [FRAMES]  uploads "Projection" and "ModelView" separately;
 *   cave_lines_glsl mvp [FRAMES]   uploads one combined "ModelViewProjectionMatrix" (the
 *                                  projection is that of glFrustum(-.1,.1,-.1,.1,.1,100):
 *                                  90 degrees vertical, near 0.1, far 100);
 *   cave_lines_glsl camera [FRAMES] as mvp, and tells the slaves its camera every frame with
 *                                  glcaveCameraMatrices (from glXGetProcAddressARB).
 * The lines, the fan and their placement are cave_lines' (tests/apps/cave_lines.c); vertices
 * live in a buffer object. The fan turns with the frame number only: runs are repeatable. */
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char* kVertex =
    "#version 120\n"
    "attribute vec3 position;\n"
    "attribute vec3 colour;\n"
    "uniform mat4 Projection;\n"
    "uniform mat4 ModelView;\n"
    "uniform mat4 ModelViewProjectionMatrix;\n"
    "uniform float combined;\n"
    "varying vec3 c;\n"
    "void main() {\n"
    "  c = colour;\n"
    "  vec4 p = vec4(position, 1.0);\n"
    "  gl_Position = combined > 0.5 ? ModelViewProjectionMatrix * p : Projection * (ModelView * p);\n"
    "}\n";
static const char* kFragment =
    "#version 120\n"
    "varying vec3 c;\n"
    "void main() { gl_FragColor = vec4(c, 1.0); }\n";

/* Column-major 4x4 helpers. */
static void identity(float* m) {
  memset(m, 0, 16 * sizeof(float));
  m[0] = m[5] = m[10] = m[15] = 1;
}
static void multiply(float* out, const float* a, const float* b) {
  float r[16];
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  memcpy(out, r, sizeof r);
}
static void frustum(float* m, float l, float r, float b, float t, float n, float f) {
  memset(m, 0, 16 * sizeof(float));
  m[0] = 2 * n / (r - l);
  m[5] = 2 * n / (t - b);
  m[8] = (r + l) / (r - l);
  m[9] = (t + b) / (t - b);
  m[10] = -(f + n) / (f - n);
  m[11] = -1;
  m[14] = -2 * f * n / (f - n);
}

static GLuint compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, NULL);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, NULL, log);
    fprintf(stderr, "cave_lines_glsl: shader: %s\n", log);
    exit(1);
  }
  return s;
}

int main(int argc, char** argv) {
  if (argc < 2 || (strcmp(argv[1], "proj") && strcmp(argv[1], "mvp") && strcmp(argv[1], "camera"))) {
    fprintf(stderr, "usage: cave_lines_glsl proj|mvp|camera [FRAMES]\n");
    return 2;
  }
  int tell_camera = !strcmp(argv[1], "camera");
  int combined = tell_camera || !strcmp(argv[1], "mvp");
  int frames = argc > 2 ? atoi(argv[2]) : 10;
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "cave_lines_glsl: cannot open the X display\n");
    return 1;
  }
  int attrs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8,   GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE,
                 8,        GLX_DEPTH_SIZE,   16,           None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attrs);
  if (!vi) {
    fprintf(stderr, "cave_lines_glsl: no RGB double-buffered visual\n");
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.event_mask = StructureNotifyMask;
  Window win = XCreateWindow(dpy, root, 0, 0, 400, 400, 0, vi->depth, InputOutput, vi->visual,
                             CWColormap | CWEventMask, &swa);
  XMapWindow(dpy, win);
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  glXMakeCurrent(dpy, win, ctx);

  GLuint prog = glCreateProgram();
  glAttachShader(prog, compile(GL_VERTEX_SHADER, kVertex));
  glAttachShader(prog, compile(GL_FRAGMENT_SHADER, kFragment));
  glBindAttribLocation(prog, 0, "position");
  glBindAttribLocation(prog, 1, "colour");
  glLinkProgram(prog);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    fprintf(stderr, "cave_lines_glsl: the program does not link\n");
    return 1;
  }
  /* Lines (4 vertices) then the fan (10), each x y z r g b. */
  float v[14 * 6];
  const float lines[4][3] = {{-4.0f, 1.0f, -0.5f}, {0.5f, 1.0f, -4.0f}, {0.3f, 1.0f, -2.5f},
                             {0.3f, -2.0f, -2.5f}};
  for (int i = 0; i < 4; ++i) {
    memcpy(&v[i * 6], lines[i], sizeof lines[i]);
    v[i * 6 + 3] = v[i * 6 + 4] = v[i * 6 + 5] = 1;
  }
  float* fan = &v[4 * 6];
  fan[0] = fan[1] = fan[2] = 0;
  fan[3] = 0.8f, fan[4] = 0.1f, fan[5] = 0.1f;
  for (int k = 0; k <= 8; ++k) {
    float a = 0.785398f * (float)k, *p = &fan[(k + 1) * 6];
    p[0] = 0.5f * cosf(a), p[1] = 0.5f * sinf(a), p[2] = 0;
    p[3] = k % 2 ? 0.1f : 0.8f, p[4] = k % 2 ? 0.7f : 0.1f, p[5] = 0.1f;
  }
  GLuint vbo;
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void*)0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void*)(3 * sizeof(float)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);

  GLint u_proj = glGetUniformLocation(prog, "Projection");
  GLint u_mv = glGetUniformLocation(prog, "ModelView");
  GLint u_mvp = glGetUniformLocation(prog, "ModelViewProjectionMatrix");
  GLint u_combined = glGetUniformLocation(prog, "combined");
  float proj[16], mv[16], mvp[16];
  frustum(proj, -0.1f, 0.1f, -0.1f, 0.1f, 0.1f, 100.0f);
  glUseProgram(prog);
  glUniform1f(u_combined, combined ? 1.0f : 0.0f);
  if (!combined) glUniformMatrix4fv(u_proj, 1, GL_FALSE, proj); /* once, as at a reshape */

  /* The CAVE camera call: a no-op stub without the shim. */
  typedef void (*CameraFn)(const float*, const float*);
  CameraFn camera = tell_camera
                        ? (CameraFn)glXGetProcAddressARB((const GLubyte*)"glcaveCameraMatrices")
                        : NULL;
  for (int f = 0; f < frames; ++f) {
    if (camera) {
      float view[16];
      identity(view);
      camera(view, proj);
    }
    glViewport(0, 0, 400, 400);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glLineWidth(3);
    identity(mv);
    if (combined) {
      multiply(mvp, proj, mv);
      glUniformMatrix4fv(u_mvp, 1, GL_FALSE, mvp);
    } else {
      glUniformMatrix4fv(u_mv, 1, GL_FALSE, mv);
    }
    glDrawArrays(GL_LINES, 0, 4);
    /* The fan: translate (-0.4, 1.4, -3), then turn 6 degrees per frame about z. */
    float a = 6.0f * (float)f * 3.14159265f / 180.0f, t[16], r[16];
    identity(t);
    t[12] = -0.4f, t[13] = 1.4f, t[14] = -3.0f;
    identity(r);
    r[0] = cosf(a), r[1] = sinf(a), r[4] = -sinf(a), r[5] = cosf(a);
    multiply(mv, t, r);
    if (combined) {
      multiply(mvp, proj, mv);
      glUniformMatrix4fv(u_mvp, 1, GL_FALSE, mvp);
    } else {
      glUniformMatrix4fv(u_mv, 1, GL_FALSE, mv);
    }
    glDrawArrays(GL_TRIANGLE_FAN, 4, 10);
    glXSwapBuffers(dpy, win);
  }
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XCloseDisplay(dpy);
  return 0;
}
