#include "slave/wall_view.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <set>

namespace glcave::slave {
namespace {

thread_local WallView* g_view = nullptr;

// GL enums used here.
constexpr uint32_t kModelView = 0x1700, kProjection = 0x1701, kTexture = 0x1702;
constexpr uint32_t kFramebuffer = 0x8D40, kDrawFramebuffer = 0x8CA9, kReadFramebuffer = 0x8CA8;
constexpr uint32_t kScissorTest = 0x0C11;

glm::dmat4 fromFloats(const float* m) {
  glm::dmat4 r;
  for (int i = 0; i < 16; ++i) glm::value_ptr(r)[i] = m[i];
  return r;
}
glm::dmat4 fromDoubles(const double* m) {
  glm::dmat4 r;
  std::memcpy(glm::value_ptr(r), m, sizeof(double) * 16);
  return r;
}

// The interceptors: GL signatures, forwarding to the current view.
void iMatrixMode(uint32_t m) {
  g_view->onMatrixMode(m);
}
void iLoadIdentity() {
  g_view->onMatrixOp([](MatrixTracker& t) { t.loadIdentity(); });
}
void iLoadMatrixf(const float* m) {
  glm::dmat4 d = fromFloats(m);
  g_view->onMatrixOp([&](MatrixTracker& t) { t.loadMatrix(d); });
}
void iLoadMatrixd(const double* m) {
  glm::dmat4 d = fromDoubles(m);
  g_view->onMatrixOp([&](MatrixTracker& t) { t.loadMatrix(d); });
}
void iMultMatrixf(const float* m) {
  glm::dmat4 d = fromFloats(m);
  g_view->onMatrixOp([&](MatrixTracker& t) { t.multMatrix(d); });
}
void iMultMatrixd(const double* m) {
  glm::dmat4 d = fromDoubles(m);
  g_view->onMatrixOp([&](MatrixTracker& t) { t.multMatrix(d); });
}
void iLoadTransposeMatrixf(const float* m) {
  glm::dmat4 d = glm::transpose(fromFloats(m));
  g_view->onMatrixOp([&](MatrixTracker& t) { t.loadMatrix(d); });
}
void iLoadTransposeMatrixd(const double* m) {
  glm::dmat4 d = glm::transpose(fromDoubles(m));
  g_view->onMatrixOp([&](MatrixTracker& t) { t.loadMatrix(d); });
}
void iMultTransposeMatrixf(const float* m) {
  glm::dmat4 d = glm::transpose(fromFloats(m));
  g_view->onMatrixOp([&](MatrixTracker& t) { t.multMatrix(d); });
}
void iMultTransposeMatrixd(const double* m) {
  glm::dmat4 d = glm::transpose(fromDoubles(m));
  g_view->onMatrixOp([&](MatrixTracker& t) { t.multMatrix(d); });
}
void iTranslatef(float x, float y, float z) {
  g_view->onMatrixOp([&](MatrixTracker& t) { t.translate(x, y, z); });
}
void iTranslated(double x, double y, double z) {
  g_view->onMatrixOp([&](MatrixTracker& t) { t.translate(x, y, z); });
}
void iRotatef(float a, float x, float y, float z) {
  g_view->onMatrixOp([&](MatrixTracker& t) { t.rotate(a, x, y, z); });
}
void iRotated(double a, double x, double y, double z) {
  g_view->onMatrixOp([&](MatrixTracker& t) { t.rotate(a, x, y, z); });
}
void iScalef(float x, float y, float z) {
  g_view->onMatrixOp([&](MatrixTracker& t) { t.scale(x, y, z); });
}
void iScaled(double x, double y, double z) {
  g_view->onMatrixOp([&](MatrixTracker& t) { t.scale(x, y, z); });
}
void iFrustum(double l, double r, double b, double t, double n, double f) {
  g_view->onMatrixOp([&](MatrixTracker& m) { m.frustum(l, r, b, t, n, f); });
}
void iOrtho(double l, double r, double b, double t, double n, double f) {
  g_view->onMatrixOp([&](MatrixTracker& m) { m.ortho(l, r, b, t, n, f); });
}
void iPushMatrix() {
  g_view->onPush();
}
void iPopMatrix() {
  g_view->onPop();
}
void iViewport(int x, int y, int w, int h) {
  g_view->onViewport(x, y, w, h, false);
}
void iScissor(int x, int y, int w, int h) {
  g_view->onViewport(x, y, w, h, true);
}
void iBindFramebuffer(uint32_t target, uint32_t fb) {
  g_view->onBindFramebuffer(target, fb);
}
// Viewport arrays (GL 4.1, ARB_viewport_array): one index each, like glViewport / glScissor.
void iViewportIndexedf(uint32_t index, float x, float y, float w, float h) {
  g_view->onViewportIndexed(index, x, y, w, h);
}
void iViewportIndexedfv(uint32_t index, const float* v) {
  if (v) g_view->onViewportIndexed(index, v[0], v[1], v[2], v[3]);
}
void iViewportArrayv(uint32_t first, int count, const float* v) {
  for (int i = 0; v && i < count; ++i)
    g_view->onViewportIndexed(first + static_cast<uint32_t>(i), v[4 * i], v[4 * i + 1],
                              v[4 * i + 2], v[4 * i + 3]);
}
void iScissorIndexed(uint32_t index, int x, int y, int w, int h) {
  g_view->onScissorIndexed(index, x, y, w, h);
}
void iScissorIndexedv(uint32_t index, const int* v) {
  if (v) g_view->onScissorIndexed(index, v[0], v[1], v[2], v[3]);
}
void iScissorArrayv(uint32_t first, int count, const int* v) {
  for (int i = 0; v && i < count; ++i)
    g_view->onScissorIndexed(first + static_cast<uint32_t>(i), v[4 * i], v[4 * i + 1], v[4 * i + 2],
                             v[4 * i + 3]);
}
void iEnable(uint32_t cap) {
  g_view->onEnable(cap, true);
}
void iDisable(uint32_t cap) {
  g_view->onEnable(cap, false);
}
void iEnablei(uint32_t cap, uint32_t index) {
  g_view->onEnableIndexed(cap, index, true);
}
void iDisablei(uint32_t cap, uint32_t index) {
  g_view->onEnableIndexed(cap, index, false);
}
void iColorMask(uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
  g_view->onColorMask(r, g, b, a);
}
void iBlitFramebuffer(int sx0, int sy0, int sx1, int sy1, int dx0, int dy0, int dx1, int dy1,
                      uint32_t mask, uint32_t filter) {
  const int src[4] = {sx0, sy0, sx1, sy1}, dst[4] = {dx0, dy0, dx1, dy1};
  g_view->onBlit(src, dst, mask, filter);
}
void iBlitNamedFramebuffer(uint32_t read, uint32_t draw, int sx0, int sy0, int sx1, int sy1,
                           int dx0, int dy0, int dx1, int dy1, uint32_t mask, uint32_t filter) {
  const int src[4] = {sx0, sy0, sx1, sy1}, dst[4] = {dx0, dy0, dx1, dy1};
  g_view->onBlitNamed(read, draw, src, dst, mask, filter);
}

void iUseProgram(uint32_t program) {
  g_view->onUseProgram(program);
}
void iLinkProgram(uint32_t program) {
  g_view->onLinkProgram(program);
}
void iUniformMatrix4fv(int location, int count, uint8_t transpose, const float* value) {
  g_view->onUniformMatrix4(0, location, count, transpose != 0, value, false);
}
void iProgramUniformMatrix4fv(uint32_t program, int location, int count, uint8_t transpose,
                              const float* value) {
  g_view->onUniformMatrix4(program, location, count, transpose != 0, value, true);
}

// Screen-sized offscreen images (ScreenTargets): the wrapped entry points, by index into
// kScreenEntries (each calls the display's function of its own name).
using Kind = ScreenTargets::Kind;
constexpr uint32_t kTexture2D = 0x0DE1, kTexture2DMultisample = 0x9100;
constexpr uint32_t kPixelUnpackBuffer = 0x88EC, kPixelUnpackBufferBinding = 0x88EF;
enum Screen : size_t {
  sTexImage2D,
  sTexStorage2D,
  sTexImage2DMultisample,
  sTexStorage2DMultisample,
  sTextureStorage2D,
  sTextureStorage2DMultisample,
  sRenderbufferStorage,
  sRenderbufferStorageEXT,
  sRenderbufferStorageMultisample,
  sNamedRenderbufferStorage,
  sNamedRenderbufferStorageMultisample,
  sTexSubImage2D,
  sCopyTexImage2D,
  sCopyTexSubImage2D,
  sFramebufferTexture,
  sFramebufferTexture2D,
  sFramebufferTexture2DEXT,
  sFramebufferTextureLayer,
  sFramebufferRenderbuffer,
  sFramebufferRenderbufferEXT,
  sNamedFramebufferTexture,
  sNamedFramebufferTextureLayer,
  sNamedFramebufferRenderbuffer,
  sDeleteTextures,
  sDeleteRenderbuffers,
  sDeleteRenderbuffersEXT,
  sDeleteFramebuffers,
  sDeleteFramebuffersEXT,
  sCount
};
template <class F>
F realAt(size_t index) {
  return reinterpret_cast<F>(g_view->real(index));
}

void iTexImage2D(uint32_t target, int level, int internal, int w, int h, int border,
                 uint32_t format, uint32_t type, const void* pixels) {
  g_view->onTexImage(target, 0, level, &w, &h,
                     {static_cast<uint32_t>(internal), format, type, false}, pixels == nullptr);
  realAt<void (*)(uint32_t, int, int, int, int, int, uint32_t, uint32_t, const void*)>(sTexImage2D)(
      target, level, internal, w, h, border, format, type, pixels);
}
void iTexStorage2D(uint32_t target, int levels, uint32_t internal, int w, int h) {
  g_view->onTexImage(target, 0, 0, &w, &h, {internal, 0, 0, true}, true);
  realAt<void (*)(uint32_t, int, uint32_t, int, int)>(sTexStorage2D)(target, levels, internal, w,
                                                                     h);
}
template <Screen S>
void iTexMultisample(uint32_t target, int samples, uint32_t internal, int w, int h, uint8_t fixed) {
  g_view->onTexImage(target, 0, 0, &w, &h, {internal, 0, 0, true}, true);
  realAt<void (*)(uint32_t, int, uint32_t, int, int, uint8_t)>(S)(target, samples, internal, w, h,
                                                                  fixed);
}
void iTextureStorage2D(uint32_t texture, int levels, uint32_t internal, int w, int h) {
  g_view->onTexImage(kTexture2D, texture, 0, &w, &h, {internal, 0, 0, true}, true);
  realAt<void (*)(uint32_t, int, uint32_t, int, int)>(sTextureStorage2D)(texture, levels, internal,
                                                                         w, h);
}
void iTextureStorage2DMultisample(uint32_t texture, int samples, uint32_t internal, int w, int h,
                                  uint8_t fixed) {
  g_view->onTexImage(kTexture2DMultisample, texture, 0, &w, &h, {internal, 0, 0, true}, true);
  realAt<void (*)(uint32_t, int, uint32_t, int, int, uint8_t)>(sTextureStorage2DMultisample)(
      texture, samples, internal, w, h, fixed);
}
template <Screen S>
void iRenderbufferStorage(uint32_t target, uint32_t internal, int w, int h) {
  g_view->onRenderbufferStorage(0, &w, &h);
  realAt<void (*)(uint32_t, uint32_t, int, int)>(S)(target, internal, w, h);
}
void iRenderbufferStorageMultisample(uint32_t target, int samples, uint32_t internal, int w,
                                     int h) {
  g_view->onRenderbufferStorage(0, &w, &h);
  realAt<void (*)(uint32_t, int, uint32_t, int, int)>(sRenderbufferStorageMultisample)(
      target, samples, internal, w, h);
}
void iNamedRenderbufferStorage(uint32_t rb, uint32_t internal, int w, int h) {
  g_view->onRenderbufferStorage(rb, &w, &h);
  realAt<void (*)(uint32_t, uint32_t, int, int)>(sNamedRenderbufferStorage)(rb, internal, w, h);
}
void iNamedRenderbufferStorageMultisample(uint32_t rb, int samples, uint32_t internal, int w,
                                          int h) {
  g_view->onRenderbufferStorage(rb, &w, &h);
  realAt<void (*)(uint32_t, int, uint32_t, int, int)>(sNamedRenderbufferStorageMultisample)(
      rb, samples, internal, w, h);
}
void iTexSubImage2D(uint32_t target, int level, int x, int y, int w, int h, uint32_t format,
                    uint32_t type, const void* pixels) {
  if (g_view->onTexSubImage(target, level, x, y, w, h, format, type, pixels)) return;
  realAt<void (*)(uint32_t, int, int, int, int, int, uint32_t, uint32_t, const void*)>(
      sTexSubImage2D)(target, level, x, y, w, h, format, type, pixels);
}
void iCopyTexImage2D(uint32_t target, int level, uint32_t internal, int x, int y, int w, int h,
                     int border) {
  g_view->onCopyTexImage(target, level, internal, x, y, w, h, border);
}
void iCopyTexSubImage2D(uint32_t target, int level, int xoff, int yoff, int x, int y, int w,
                        int h) {
  g_view->onCopyTexSubImage(target, level, xoff, yoff, x, y, w, h);
}
void iFramebufferTexture(uint32_t target, uint32_t attachment, uint32_t texture, int level) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, int)>(sFramebufferTexture)(target, attachment,
                                                                           texture, level);
  g_view->onAttach(target, 0, false, attachment, Kind::kTexture, texture);
}
template <Screen S>
void iFramebufferTexture2D(uint32_t target, uint32_t attachment, uint32_t textarget,
                           uint32_t texture, int level) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, uint32_t, int)>(S)(target, attachment, textarget,
                                                                   texture, level);
  // A cube map's face or a rectangle texture is never a scaled image; 0 detaches.
  g_view->onAttach(target, 0, false, attachment, Kind::kTexture, texture);
}
void iFramebufferTextureLayer(uint32_t target, uint32_t attachment, uint32_t texture, int level,
                              int layer) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, int, int)>(sFramebufferTextureLayer)(
      target, attachment, texture, level, layer);
  g_view->onAttach(target, 0, false, attachment, Kind::kTexture, texture);
}
template <Screen S>
void iFramebufferRenderbuffer(uint32_t target, uint32_t attachment, uint32_t rbtarget,
                              uint32_t rb) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, uint32_t)>(S)(target, attachment, rbtarget, rb);
  g_view->onAttach(target, 0, false, attachment, Kind::kRenderbuffer, rb);
}
void iNamedFramebufferTexture(uint32_t fb, uint32_t attachment, uint32_t texture, int level) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, int)>(sNamedFramebufferTexture)(fb, attachment,
                                                                                texture, level);
  g_view->onAttach(0, fb, true, attachment, Kind::kTexture, texture);
}
void iNamedFramebufferTextureLayer(uint32_t fb, uint32_t attachment, uint32_t texture, int level,
                                   int layer) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, int, int)>(sNamedFramebufferTextureLayer)(
      fb, attachment, texture, level, layer);
  g_view->onAttach(0, fb, true, attachment, Kind::kTexture, texture);
}
void iNamedFramebufferRenderbuffer(uint32_t fb, uint32_t attachment, uint32_t rbtarget,
                                   uint32_t rb) {
  realAt<void (*)(uint32_t, uint32_t, uint32_t, uint32_t)>(sNamedFramebufferRenderbuffer)(
      fb, attachment, rbtarget, rb);
  g_view->onAttach(0, fb, true, attachment, Kind::kRenderbuffer, rb);
}
template <Screen S, Kind K, bool Framebuffers>
void iDelete(int n, const uint32_t* names) {
  realAt<void (*)(int, const uint32_t*)>(S)(n, names);
  g_view->onDelete(K, n, names, Framebuffers);
}

struct ScreenEntry {
  Screen index;
  const char* name;
  void* fn;
};
template <class F>
void* fnPtr(F f) {
  return reinterpret_cast<void*>(f);
}
const ScreenEntry kScreenEntries[] = {
    {sTexImage2D, "glTexImage2D", fnPtr(iTexImage2D)},
    {sTexStorage2D, "glTexStorage2D", fnPtr(iTexStorage2D)},
    {sTexImage2DMultisample, "glTexImage2DMultisample",
     fnPtr(iTexMultisample<sTexImage2DMultisample>)},
    {sTexStorage2DMultisample, "glTexStorage2DMultisample",
     fnPtr(iTexMultisample<sTexStorage2DMultisample>)},
    {sTextureStorage2D, "glTextureStorage2D", fnPtr(iTextureStorage2D)},
    {sTextureStorage2DMultisample, "glTextureStorage2DMultisample",
     fnPtr(iTextureStorage2DMultisample)},
    {sRenderbufferStorage, "glRenderbufferStorage",
     fnPtr(iRenderbufferStorage<sRenderbufferStorage>)},
    {sRenderbufferStorageEXT, "glRenderbufferStorageEXT",
     fnPtr(iRenderbufferStorage<sRenderbufferStorageEXT>)},
    {sRenderbufferStorageMultisample, "glRenderbufferStorageMultisample",
     fnPtr(iRenderbufferStorageMultisample)},
    {sNamedRenderbufferStorage, "glNamedRenderbufferStorage", fnPtr(iNamedRenderbufferStorage)},
    {sNamedRenderbufferStorageMultisample, "glNamedRenderbufferStorageMultisample",
     fnPtr(iNamedRenderbufferStorageMultisample)},
    {sTexSubImage2D, "glTexSubImage2D", fnPtr(iTexSubImage2D)},
    {sCopyTexImage2D, "glCopyTexImage2D", fnPtr(iCopyTexImage2D)},
    {sCopyTexSubImage2D, "glCopyTexSubImage2D", fnPtr(iCopyTexSubImage2D)},
    {sFramebufferTexture, "glFramebufferTexture", fnPtr(iFramebufferTexture)},
    {sFramebufferTexture2D, "glFramebufferTexture2D",
     fnPtr(iFramebufferTexture2D<sFramebufferTexture2D>)},
    {sFramebufferTexture2DEXT, "glFramebufferTexture2DEXT",
     fnPtr(iFramebufferTexture2D<sFramebufferTexture2DEXT>)},
    {sFramebufferTextureLayer, "glFramebufferTextureLayer", fnPtr(iFramebufferTextureLayer)},
    {sFramebufferRenderbuffer, "glFramebufferRenderbuffer",
     fnPtr(iFramebufferRenderbuffer<sFramebufferRenderbuffer>)},
    {sFramebufferRenderbufferEXT, "glFramebufferRenderbufferEXT",
     fnPtr(iFramebufferRenderbuffer<sFramebufferRenderbufferEXT>)},
    {sNamedFramebufferTexture, "glNamedFramebufferTexture", fnPtr(iNamedFramebufferTexture)},
    {sNamedFramebufferTextureLayer, "glNamedFramebufferTextureLayer",
     fnPtr(iNamedFramebufferTextureLayer)},
    {sNamedFramebufferRenderbuffer, "glNamedFramebufferRenderbuffer",
     fnPtr(iNamedFramebufferRenderbuffer)},
    {sDeleteTextures, "glDeleteTextures", fnPtr(iDelete<sDeleteTextures, Kind::kTexture, false>)},
    {sDeleteRenderbuffers, "glDeleteRenderbuffers",
     fnPtr(iDelete<sDeleteRenderbuffers, Kind::kRenderbuffer, false>)},
    {sDeleteRenderbuffersEXT, "glDeleteRenderbuffersEXT",
     fnPtr(iDelete<sDeleteRenderbuffersEXT, Kind::kRenderbuffer, false>)},
    {sDeleteFramebuffers, "glDeleteFramebuffers",
     fnPtr(iDelete<sDeleteFramebuffers, Kind::kTexture, true>)},
    {sDeleteFramebuffersEXT, "glDeleteFramebuffersEXT",
     fnPtr(iDelete<sDeleteFramebuffersEXT, Kind::kTexture, true>)},
};
static_assert(std::size(kScreenEntries) == sCount);

struct Entry {
  const char* name;
  void* fn;
};
const Entry kIntercepted[] = {
    {"glMatrixMode", reinterpret_cast<void*>(iMatrixMode)},
    {"glLoadIdentity", reinterpret_cast<void*>(iLoadIdentity)},
    {"glLoadMatrixf", reinterpret_cast<void*>(iLoadMatrixf)},
    {"glLoadMatrixd", reinterpret_cast<void*>(iLoadMatrixd)},
    {"glMultMatrixf", reinterpret_cast<void*>(iMultMatrixf)},
    {"glMultMatrixd", reinterpret_cast<void*>(iMultMatrixd)},
    {"glLoadTransposeMatrixf", reinterpret_cast<void*>(iLoadTransposeMatrixf)},
    {"glLoadTransposeMatrixd", reinterpret_cast<void*>(iLoadTransposeMatrixd)},
    {"glMultTransposeMatrixf", reinterpret_cast<void*>(iMultTransposeMatrixf)},
    {"glMultTransposeMatrixd", reinterpret_cast<void*>(iMultTransposeMatrixd)},
    {"glTranslatef", reinterpret_cast<void*>(iTranslatef)},
    {"glTranslated", reinterpret_cast<void*>(iTranslated)},
    {"glRotatef", reinterpret_cast<void*>(iRotatef)},
    {"glRotated", reinterpret_cast<void*>(iRotated)},
    {"glScalef", reinterpret_cast<void*>(iScalef)},
    {"glScaled", reinterpret_cast<void*>(iScaled)},
    {"glFrustum", reinterpret_cast<void*>(iFrustum)},
    {"glOrtho", reinterpret_cast<void*>(iOrtho)},
    {"glPushMatrix", reinterpret_cast<void*>(iPushMatrix)},
    {"glPopMatrix", reinterpret_cast<void*>(iPopMatrix)},
    {"glViewport", reinterpret_cast<void*>(iViewport)},
    {"glScissor", reinterpret_cast<void*>(iScissor)},
    {"glBindFramebuffer", reinterpret_cast<void*>(iBindFramebuffer)},
    {"glBindFramebufferEXT", reinterpret_cast<void*>(iBindFramebuffer)},
    {"glEnable", reinterpret_cast<void*>(iEnable)},
    {"glDisable", reinterpret_cast<void*>(iDisable)},
    {"glColorMask", reinterpret_cast<void*>(iColorMask)},
    {"glBlitFramebuffer", reinterpret_cast<void*>(iBlitFramebuffer)},
    {"glUseProgram", reinterpret_cast<void*>(iUseProgram)},
    {"glLinkProgram", reinterpret_cast<void*>(iLinkProgram)},
    {"glUniformMatrix4fv", reinterpret_cast<void*>(iUniformMatrix4fv)},
    {"glProgramUniformMatrix4fv", reinterpret_cast<void*>(iProgramUniformMatrix4fv)},
};
// Intercepted only where the display has the entry point they forward to (`needs`): the
// desktop name or, on a GLES driver, the OES / NV / EXT one (getFirst). The extension
// spellings are gl.xml aliases of the desktop commands (the stream carries the desktop one).
enum class Needs { kViewportIndexed, kScissorIndexed, kEnableIndexed, kBlitNamed };
struct EntryIfReal {
  const char* name;
  void* fn;
  Needs needs;
};
const EntryIfReal kInterceptedIfReal[] = {
    {"glViewportIndexedf", reinterpret_cast<void*>(iViewportIndexedf), Needs::kViewportIndexed},
    {"glViewportIndexedfv", reinterpret_cast<void*>(iViewportIndexedfv), Needs::kViewportIndexed},
    {"glViewportArrayv", reinterpret_cast<void*>(iViewportArrayv), Needs::kViewportIndexed},
    {"glScissorIndexed", reinterpret_cast<void*>(iScissorIndexed), Needs::kScissorIndexed},
    {"glScissorIndexedv", reinterpret_cast<void*>(iScissorIndexedv), Needs::kScissorIndexed},
    {"glScissorArrayv", reinterpret_cast<void*>(iScissorArrayv), Needs::kScissorIndexed},
    {"glViewportIndexedfOES", reinterpret_cast<void*>(iViewportIndexedf), Needs::kViewportIndexed},
    {"glViewportIndexedfvOES", reinterpret_cast<void*>(iViewportIndexedfv),
     Needs::kViewportIndexed},
    {"glViewportArrayvOES", reinterpret_cast<void*>(iViewportArrayv), Needs::kViewportIndexed},
    {"glScissorIndexedOES", reinterpret_cast<void*>(iScissorIndexed), Needs::kScissorIndexed},
    {"glScissorIndexedvOES", reinterpret_cast<void*>(iScissorIndexedv), Needs::kScissorIndexed},
    {"glScissorArrayvOES", reinterpret_cast<void*>(iScissorArrayv), Needs::kScissorIndexed},
    {"glViewportIndexedfNV", reinterpret_cast<void*>(iViewportIndexedf), Needs::kViewportIndexed},
    {"glViewportIndexedfvNV", reinterpret_cast<void*>(iViewportIndexedfv), Needs::kViewportIndexed},
    {"glViewportArrayvNV", reinterpret_cast<void*>(iViewportArrayv), Needs::kViewportIndexed},
    {"glScissorIndexedNV", reinterpret_cast<void*>(iScissorIndexed), Needs::kScissorIndexed},
    {"glScissorIndexedvNV", reinterpret_cast<void*>(iScissorIndexedv), Needs::kScissorIndexed},
    {"glScissorArrayvNV", reinterpret_cast<void*>(iScissorArrayv), Needs::kScissorIndexed},
    {"glEnablei", reinterpret_cast<void*>(iEnablei), Needs::kEnableIndexed},
    {"glEnableiOES", reinterpret_cast<void*>(iEnablei), Needs::kEnableIndexed},
    {"glEnableiEXT", reinterpret_cast<void*>(iEnablei), Needs::kEnableIndexed},
    {"glEnableiNV", reinterpret_cast<void*>(iEnablei), Needs::kEnableIndexed},
    {"glEnableIndexedEXT", reinterpret_cast<void*>(iEnablei), Needs::kEnableIndexed},
    {"glDisablei", reinterpret_cast<void*>(iDisablei), Needs::kEnableIndexed},
    {"glDisableiOES", reinterpret_cast<void*>(iDisablei), Needs::kEnableIndexed},
    {"glDisableiEXT", reinterpret_cast<void*>(iDisablei), Needs::kEnableIndexed},
    {"glDisableiNV", reinterpret_cast<void*>(iDisablei), Needs::kEnableIndexed},
    {"glDisableIndexedEXT", reinterpret_cast<void*>(iDisablei), Needs::kEnableIndexed},
    {"glBlitNamedFramebuffer", reinterpret_cast<void*>(iBlitNamedFramebuffer), Needs::kBlitNamed},
};

template <class F>
F get(const std::function<void*(const char*)>& real, const char* name) {
  return reinterpret_cast<F>(real(name));
}
// The first of `names` the display has (the desktop name first, then its GLES spellings).
template <class F>
F getFirst(const std::function<void*(const char*)>& real,
           std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (void* p = real(n)) return reinterpret_cast<F>(p);
  return nullptr;
}

}  // namespace

std::optional<WallViewConfig> wallViewFromConfig(const cave::CaveConfig& cave,
                                                 const std::string& wall_name,
                                                 const std::string& eye, std::string* error) {
  const cave::Wall* w = cave.wall(wall_name);
  if (!w) {
    std::string names;
    for (const auto& x : cave.walls) names += (names.empty() ? "" : ", ") + x.name;
    if (error) *error = "--wall " + wall_name + ": no such wall (the config has " + names + ")";
    return std::nullopt;
  }
  WallViewConfig wv;
  wv.wall = *w;
  if (eye == "left") {
    wv.eye = cave::Eye::kLeft;
  } else if (eye == "right") {
    wv.eye = cave::Eye::kRight;
  } else if (eye != "centre") {
    if (error) *error = "--eye " + eye + ": expected left, right or centre";
    return std::nullopt;
  }
  wv.eye_separation = cave.eye_separation;
  wv.near = cave.near;
  wv.far = cave.far;
  wv.world_origin = cave.world_origin;
  wv.world_scale = cave.world_scale;
  wv.program = cave.program;
  const char* scale = std::getenv("GLCAVE_SCALE_OFFSCREEN");
  wv.scale_offscreen = !(scale && std::strcmp(scale, "0") == 0);
  return wv;
}

WallView::WallView(WallViewConfig config, std::function<void*(const char*)> real)
    : cfg_(std::move(config)), real_(std::move(real)) {
  configured_stereo_ = cfg_.wall.stereo;
  configured_eye_ = cfg_.eye;
  matrix_mode_ = get<decltype(matrix_mode_)>(real_, "glMatrixMode");
  load_matrixd_ = get<decltype(load_matrixd_)>(real_, "glLoadMatrixd");
  push_ = get<decltype(push_)>(real_, "glPushMatrix");
  pop_ = get<decltype(pop_)>(real_, "glPopMatrix");
  viewport_ = get<decltype(viewport_)>(real_, "glViewport");
  scissor_ = get<decltype(scissor_)>(real_, "glScissor");
  bind_fb_ = get<decltype(bind_fb_)>(real_, "glBindFramebuffer");
  bind_fb_ext_ = get<decltype(bind_fb_ext_)>(real_, "glBindFramebufferEXT");
  enable_ = get<decltype(enable_)>(real_, "glEnable");
  disable_ = get<decltype(disable_)>(real_, "glDisable");
  color_mask_ = get<decltype(color_mask_)>(real_, "glColorMask");
  blit_ = get<decltype(blit_)>(real_, "glBlitFramebuffer");
  blit_named_ = get<decltype(blit_named_)>(real_, "glBlitNamedFramebuffer");
  viewport_indexed_ = getFirst<decltype(viewport_indexed_)>(
      real_, {"glViewportIndexedf", "glViewportIndexedfOES", "glViewportIndexedfNV"});
  scissor_indexed_ = getFirst<decltype(scissor_indexed_)>(
      real_, {"glScissorIndexed", "glScissorIndexedOES", "glScissorIndexedNV"});
  enablei_ = getFirst<decltype(enablei_)>(
      real_, {"glEnablei", "glEnableiOES", "glEnableiEXT", "glEnableiNV", "glEnableIndexedEXT"});
  disablei_ = getFirst<decltype(disablei_)>(real_, {"glDisablei", "glDisableiOES", "glDisableiEXT",
                                                    "glDisableiNV", "glDisableIndexedEXT"});
  use_program_ = get<decltype(use_program_)>(real_, "glUseProgram");
  link_program_ = get<decltype(link_program_)>(real_, "glLinkProgram");
  uniform_m4_ = get<decltype(uniform_m4_)>(real_, "glUniformMatrix4fv");
  program_uniform_m4_ = get<decltype(program_uniform_m4_)>(real_, "glProgramUniformMatrix4fv");
  get_programiv_ = get<decltype(get_programiv_)>(real_, "glGetProgramiv");
  get_active_uniform_ = get<decltype(get_active_uniform_)>(real_, "glGetActiveUniform");
  get_uniform_location_ = get<decltype(get_uniform_location_)>(real_, "glGetUniformLocation");
  is_program_ = get<decltype(is_program_)>(real_, "glIsProgram");
  get_integerv_ = get<decltype(get_integerv_)>(real_, "glGetIntegerv");
  bind_buffer_ = get<decltype(bind_buffer_)>(real_, "glBindBuffer");
  get_texture_parameteriv_ =
      get<decltype(get_texture_parameteriv_)>(real_, "glGetTextureParameteriv");
  tex_image_2d_ = get<decltype(tex_image_2d_)>(real_, "glTexImage2D");
  copy_tex_sub_image_2d_ = get<decltype(copy_tex_sub_image_2d_)>(real_, "glCopyTexSubImage2D");
  copy_tex_image_2d_ = get<decltype(copy_tex_image_2d_)>(real_, "glCopyTexImage2D");
  gen_textures_ = get<decltype(gen_textures_)>(real_, "glGenTextures");
  delete_textures_ = get<decltype(delete_textures_)>(real_, "glDeleteTextures");
  bind_texture_ = get<decltype(bind_texture_)>(real_, "glBindTexture");
  gen_framebuffers_ = get<decltype(gen_framebuffers_)>(real_, "glGenFramebuffers");
  delete_framebuffers_ = get<decltype(delete_framebuffers_)>(real_, "glDeleteFramebuffers");
  framebuffer_texture_2d_ = get<decltype(framebuffer_texture_2d_)>(real_, "glFramebufferTexture2D");
  check_framebuffer_status_ =
      get<decltype(check_framebuffer_status_)>(real_, "glCheckFramebufferStatus");
  read_buffer_ = get<decltype(read_buffer_)>(real_, "glReadBuffer");
  draw_buffer_ = get<decltype(draw_buffer_)>(real_, "glDrawBuffer");
  reals_.assign(sCount, nullptr);
  for (const auto& e : kScreenEntries) reals_[e.index] = real_(e.name);
  g_view = this;
}

WallView::~WallView() {
  if (g_view == this) g_view = nullptr;
}

void* WallView::resolve(const char* name) {
  for (const auto& e : kIntercepted)
    if (std::strcmp(e.name, name) == 0) return e.fn;
  for (const auto& e : kInterceptedIfReal) {
    if (std::strcmp(e.name, name) != 0) continue;
    bool has = false;
    switch (e.needs) {
      case Needs::kViewportIndexed:
        has = viewport_indexed_ != nullptr;
        break;
      case Needs::kScissorIndexed:
        has = scissor_indexed_ != nullptr;
        break;
      case Needs::kEnableIndexed:
        has = enablei_ != nullptr && disablei_ != nullptr;
        break;
      case Needs::kBlitNamed:
        has = blit_named_ != nullptr;
        break;
    }
    return has ? e.fn : real_(name);
  }
  if (cfg_.scale_offscreen && get_integerv_)
    for (const auto& e : kScreenEntries)
      if (std::strcmp(e.name, name) == 0) return reals_[e.index] ? e.fn : nullptr;
  return real_(name);
}

std::vector<cave::Eye> WallView::passEyes() const {
  if (cfg_.eye != cave::Eye::kCentre) return {cfg_.eye};
  switch (cfg_.wall.stereo) {
    case cave::Stereo::kSideBySide:
    case cave::Stereo::kTopBottom:
    case cave::Stereo::kAnaglyph:
      return {cave::Eye::kLeft, cave::Eye::kRight};
    default:
      return {cave::Eye::kCentre};
  }
}

void WallView::beginPass(const tracking::Pose& head, cave::Eye eye, int index) {
  g_view = this;
  eye_ = eye;
  pass_ = index;
  if (index == 0) {
    frame_start_ = {tracker_,     draw_fb_,       read_fb_,      has_viewport_,
                    has_scissor_, app_viewport_,  app_scissor_,  app_scissor_on_,
                    app_mask_,    app_viewports_, app_scissors_, app_scissor_on_indexed_};
  } else {
    // The second eye starts where the first did: the program's matrices, framebuffer
    // bindings, viewport, scissor and mask as they were when the frame began.
    const Managed& m = frame_start_;
    tracker_ = m.tracker;
    draw_fb_ = m.draw_fb;
    read_fb_ = m.read_fb;
    has_viewport_ = m.has_viewport;
    has_scissor_ = m.has_scissor;
    app_viewport_ = m.viewport;
    app_scissor_ = m.scissor;
    app_scissor_on_ = m.scissor_on;
    app_mask_ = m.color_mask;
    app_viewports_ = m.viewports;
    app_scissors_ = m.scissors;
    app_scissor_on_indexed_ = m.scissor_on_indexed;
    if (matrix_mode_ && load_matrixd_) {
      for (MatrixMode mm : {MatrixMode::kTexture, MatrixMode::kModelView}) {
        matrix_mode_(mm == MatrixMode::kTexture ? kTexture : kModelView);
        load_matrixd_(glm::value_ptr(tracker_.current(mm)));
      }
    }
    auto bind = bind_fb_ ? bind_fb_ : bind_fb_ext_;
    if (bind) {
      if (draw_fb_ == read_fb_) {
        bind(kFramebuffer, draw_fb_);
      } else {
        bind(kDrawFramebuffer, draw_fb_);
        bind(kReadFramebuffer, read_fb_);
      }
    }
  }
  glm::dvec3 eye_pos = cave::eyePosition(head, eye, cfg_.eye_separation);
  if (cfg_.wall.mount == cave::Mount::kHead) {
    // An HMD's screens move with the head: express the eye in head space.
    eye_pos = glm::inverse(head.orientation) * (eye_pos - head.position);
  }
  auto p = cave::projectionFor(cfg_.wall.screen, cfg_.wall.basis, eye_pos, cfg_.near, cfg_.far);
  hidden_ = p.status != cave::EyeStatus::kOk;
  if (hidden_) {
    ++frames_hidden_;
    wall_clip_ = glm::dmat4(0.0);  // every vertex clipped: the wall shows only its clear colour
  } else {
    glm::dmat4 world = trackerFromAppEye(cfg_.world_origin, cfg_.world_scale);
    if (cfg_.wall.mount == cave::Mount::kHead) {
      glm::dmat4 headFromTracker = glm::mat4_cast(glm::inverse(head.orientation)) *
                                   glm::translate(glm::dmat4(1.0), -head.position);
      world = headFromTracker * world;
    }
    wall_clip_ = p.clipFromTracker * world;
  }
  // The program may load its projection once (glxgears does, at reshape): reload it for
  // this frame's head (and, in a later pass, put the program's matrix mode back).
  bool perspective = tracker_.projectionKind() == ProjectionKind::kPerspective;
  if ((perspective || index > 0) && matrix_mode_ && load_matrixd_) {
    matrix_mode_(kProjection);
    load_matrixd_(glm::value_ptr(tracker_.projectionForWall(wall_clip_)));
    matrix_mode_(tracker_.mode() == MatrixMode::kModelView
                     ? kModelView
                     : (tracker_.mode() == MatrixMode::kProjection ? kProjection : kTexture));
  }
  // Shader programs may set their camera once, too.
  reapplyUniforms();
  // One eye of several: its half of the wall (the program may set its viewport only at
  // reshape) and its colour channels.
  if (index > 0 || split() || cfg_.wall.stereo == cave::Stereo::kAnaglyph || reapply_) {
    applyViewport();
    applyScissor(true);
    applyColorMask();
  }
  reapply_ = false;
}

bool WallView::setStereo(std::optional<cave::Stereo> mode) {
  cave::Stereo stereo = configured_stereo_;
  cave::Eye eye = configured_eye_;
  if (mode) {
    if (configured_eye_ != cave::Eye::kCentre) {
      if (*mode == cave::Stereo::kMono) eye = cave::Eye::kCentre;
    } else if (configured_stereo_ != cave::Stereo::kQuadBuffer) {
      stereo = *mode;
    }
  }
  if (stereo == cfg_.wall.stereo && eye == cfg_.eye) return false;
  cfg_.wall.stereo = stereo;
  cfg_.eye = eye;
  reapply_ = true;
  return true;
}

cave::Rect WallView::area() const {
  return cave::eyeArea(cfg_.wall.stereo, eye_, cfg_.wall.width, cfg_.wall.height);
}

bool WallView::split() const {
  cave::Rect a = area();
  return !(a == cave::Rect{0, 0, cfg_.wall.width, cfg_.wall.height});
}

void WallView::applyViewport() {
  if (!viewport_) return;
  applyViewport0();
  // The indices the program set one by one (glViewportIndexedf, glViewportArrayv) after its
  // last glViewport, mapped as that one is.
  if (viewport_indexed_)
    for (const auto& [i, v] : app_viewports_) {
      auto m = mapViewportF(v);
      viewport_indexed_(i, m[0], m[1], m[2], m[3]);
    }
}

void WallView::applyViewport0() {
  if (draw_fb_ != 0) {
    if (!has_viewport_) return;
    cave::Rect r = app_viewport_;
    if (auto sc = fbScale(draw_fb_)) r = ScreenTargets::map(r, *sc);
    viewport_(r.x, r.y, r.width, r.height);
    return;
  }
  cave::Rect full{0, 0, master_w_, master_h_};
  cave::Rect r =
      cave::mapViewport(has_viewport_ ? app_viewport_ : full, master_w_, master_h_, area());
  viewport_(r.x, r.y, r.width, r.height);
}

std::array<float, 4> WallView::mapViewportF(const std::array<float, 4>& v) const {
  // As applyViewport0 maps an integer viewport, without rounding: by the scale of a framebuffer
  // object of screen-sized images, onto the eye's area on the window, else unchanged.
  double mw = 0, mh = 0;
  cave::Rect to;
  if (draw_fb_ != 0) {
    auto sc = fbScale(draw_fb_);
    if (!sc) return v;
    mw = sc->master_w, mh = sc->master_h, to = {0, 0, sc->wall_w, sc->wall_h};
  } else {
    if (master_w_ <= 0 || master_h_ <= 0) return v;
    mw = master_w_, mh = master_h_, to = area();
  }
  const double sx = to.width / mw, sy = to.height / mh;
  return {static_cast<float>(to.x + v[0] * sx), static_cast<float>(to.y + v[1] * sy),
          static_cast<float>(v[2] * sx), static_cast<float>(v[3] * sy)};
}

cave::Rect WallView::mapScissor(const cave::Rect& r) const {
  // The program's scissor rectangle as applyScissor maps it (without the eye's half).
  if (draw_fb_ != 0) {
    if (auto sc = fbScale(draw_fb_)) return ScreenTargets::map(r, *sc);
    return r;
  }
  return master_w_ <= 0 ? r : cave::mapViewport(r, master_w_, master_h_, area());
}

void WallView::applyScissor(bool set_enable) {
  if (!scissor_) return;
  if (draw_fb_ != 0 || !split()) {
    // The program's scissor: its rectangle (mapped on the window) and its enable.
    if (has_scissor_) {
      cave::Rect r = mapScissor(app_scissor_);
      scissor_(r.x, r.y, r.width, r.height);
    }
    if (scissor_indexed_)  // indices set one by one after the last glScissor: mapped alike
      for (const auto& [i, s] : app_scissors_) {
        cave::Rect r = mapScissor(s);
        scissor_indexed_(i, r.x, r.y, r.width, r.height);
      }
    if (!set_enable) return;
    if (auto fn = app_scissor_on_ ? enable_ : disable_) fn(kScissorTest);
    // The indices whose test the program set alone, where it differs from glEnable's.
    for (const auto& [i, on] : app_scissor_on_indexed_)
      if (on != app_scissor_on_)
        if (auto fn = on ? enablei_ : disablei_) fn(kScissorTest, i);
    return;
  }
  // Half a wall: every index always scissored to the eye's half, intersected with the
  // program's rectangle of that index where the program's test of it is on.
  const cave::Rect a = area();
  auto within = [&](const cave::Rect& s) {
    const cave::Rect m = cave::mapViewport(s, master_w_, master_h_, a);
    int x0 = std::max(a.x, m.x), y0 = std::max(a.y, m.y);
    int x1 = std::min(a.x + a.width, m.x + m.width), y1 = std::min(a.y + a.height, m.y + m.height);
    return cave::Rect{x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
  };
  const cave::Rect r = app_scissor_on_ && has_scissor_ ? within(app_scissor_) : a;
  scissor_(r.x, r.y, r.width, r.height);
  if (scissor_indexed_) {
    // Each index the program set alone (its rectangle or its test): within the half.
    std::set<uint32_t> alone;
    for (const auto& [i, rect] : app_scissors_) alone.insert(i);
    for (const auto& [i, on] : app_scissor_on_indexed_) alone.insert(i);
    for (uint32_t i : alone) {
      auto own = app_scissors_.find(i);
      cave::Rect ri = a;
      if (scissorOn(i) && own != app_scissors_.end())
        ri = within(own->second);
      else if (scissorOn(i) && has_scissor_)
        ri = within(app_scissor_);
      scissor_indexed_(i, ri.x, ri.y, ri.width, ri.height);
    }
  }
  if (enable_) enable_(kScissorTest);
}

bool WallView::scissorOn(uint32_t index) const {
  auto it = app_scissor_on_indexed_.find(index);
  return it == app_scissor_on_indexed_.end() ? app_scissor_on_ : it->second;
}

void WallView::applyColorMask() {
  if (!color_mask_) return;
  std::array<bool, 4> m = app_mask_;
  if (draw_fb_ == 0 && cfg_.wall.stereo == cave::Stereo::kAnaglyph) {
    auto eye = cave::anaglyphMask(eye_);
    for (int i = 0; i < 4; ++i) m[i] = m[i] && eye[i];
  }
  color_mask_(m[0], m[1], m[2], m[3]);
}

void WallView::masterSize(int width, int height) {
  master_w_ = width;
  master_h_ = height;
}

void WallView::onMatrixMode(uint32_t mode) {
  tracker_.matrixMode(mode == kProjection
                          ? MatrixMode::kProjection
                          : (mode == kTexture ? MatrixMode::kTexture : MatrixMode::kModelView));
  if (matrix_mode_) matrix_mode_(mode);
}

void WallView::load() {
  if (!load_matrixd_) return;
  if (tracker_.mode() == MatrixMode::kProjection)
    load_matrixd_(glm::value_ptr(tracker_.projectionForWall(wall_clip_)));
  else
    load_matrixd_(glm::value_ptr(tracker_.current()));
}

void WallView::onMatrixOp(const std::function<void(MatrixTracker&)>& op) {
  op(tracker_);
  load();
}

void WallView::onPush() {
  tracker_.push();
  if (push_) push_();
}

void WallView::onPop() {
  tracker_.pop();
  if (pop_) pop_();
  load();
}

void WallView::onViewport(int x, int y, int w, int h, bool scissor) {
  if (scissor) {
    app_scissor_ = {x, y, w, h};
    has_scissor_ = true;
    app_scissors_.clear();  // glScissor sets every index's
    applyScissor(false);
  } else {
    app_viewport_ = {x, y, w, h};
    has_viewport_ = true;
    app_viewports_.clear();  // glViewport sets every index's
    if (draw_fb_ == 0) window_viewport_ = app_viewport_;
    // Framebuffer objects keep the program's numbers, but for screen-sized images' scale.
    if (draw_fb_ == 0 && master_w_ <= 0) {
      if (viewport_) viewport_(x, y, w, h);
      return;
    }
    applyViewport();
  }
}

void WallView::onViewportIndexed(uint32_t index, float x, float y, float w, float h) {
  if (!viewport_indexed_) return;
  if (index >= maxViewports()) {  // GL's error, unchanged and not kept
    viewport_indexed_(index, x, y, w, h);
    return;
  }
  // Index 0 is GL_VIEWPORT: on the window, the viewport screen-sized images are told by.
  if (index == 0 && draw_fb_ == 0)
    window_viewport_ = {static_cast<int>(x), static_cast<int>(y), static_cast<int>(w),
                        static_cast<int>(h)};
  app_viewports_[index] = {x, y, w, h};
  auto m = mapViewportF({x, y, w, h});
  viewport_indexed_(index, m[0], m[1], m[2], m[3]);
}

uint32_t WallView::maxViewports() {
  if (max_viewports_ == 0) {
    constexpr uint32_t kMaxViewports = 0x825B;
    int n = 0;
    if (get_integerv_) get_integerv_(kMaxViewports, &n);
    max_viewports_ = n > 0 ? static_cast<uint32_t>(std::min(n, 1024)) : 16;  // 16: GL's minimum
  }
  return max_viewports_;
}

void WallView::onScissorIndexed(uint32_t index, int x, int y, int w, int h) {
  if (!scissor_indexed_) return;
  if (index >= maxViewports()) {
    scissor_indexed_(index, x, y, w, h);
    return;
  }
  app_scissors_[index] = {x, y, w, h};
  applyScissor(false);
}

void WallView::onEnableIndexed(uint32_t cap, uint32_t index, bool on) {
  if (cap != kScissorTest || index >= maxViewports()) {  // (past the last index: GL's error)
    if (auto fn = on ? enablei_ : disablei_) fn(cap, index);
    return;
  }
  app_scissor_on_indexed_[index] = on;
  if (draw_fb_ == 0 && split()) {
    applyScissor(false);  // the index's rectangle within the eye's part, still scissored
    return;
  }
  if (auto fn = on ? enablei_ : disablei_) fn(cap, index);
}

std::optional<ScreenTargets::Scale> WallView::fbScale(uint32_t fb) const {
  if (fb == 0 || !cfg_.scale_offscreen) return std::nullopt;
  return screen_.framebufferScale(fb);
}

int WallView::drawMapping(uint32_t fb, ScreenTargets::Scale* scale) const {
  if (fb == 0) return master_w_ > 0 && !(area() == cave::Rect{0, 0, master_w_, master_h_}) ? 1 : 0;
  if (auto sc = fbScale(fb)) {
    *scale = *sc;
    return 2;
  }
  return 0;
}

bool WallView::mapRead(cave::Rect* r) const {
  if (read_fb_ == 0) {
    if (master_w_ <= 0) return false;
    *r = cave::mapViewport(*r, master_w_, master_h_, area());
    return true;
  }
  auto sc = fbScale(read_fb_);
  if (!sc) return false;
  *r = ScreenTargets::map(*r, *sc);
  return true;
}

uint32_t WallView::boundTexture(uint32_t target) const {
  constexpr uint32_t kBinding2D = 0x8069, kBinding2DMultisample = 0x9104;
  int t = 0;
  if (get_integerv_) get_integerv_(target == kTexture2D ? kBinding2D : kBinding2DMultisample, &t);
  return static_cast<uint32_t>(t);
}

void WallView::onBindFramebuffer(uint32_t target, uint32_t fb) {
  uint32_t old_draw = draw_fb_;
  ScreenTargets::Scale s0, s1;
  const int m0 = drawMapping(old_draw, &s0);
  if (target == kFramebuffer || target == kDrawFramebuffer) draw_fb_ = fb;
  if (target == kFramebuffer || target == kReadFramebuffer) read_fb_ = fb;
  auto fn = bind_fb_ ? bind_fb_ : bind_fb_ext_;
  if (fn) fn(target, fb);
  // Between the window and a framebuffer object, what the wall changes on the window only
  // (the eye's half, the anaglyph mask) must follow.
  if ((old_draw == 0) != (draw_fb_ == 0) &&
      (split() || cfg_.wall.stereo == cave::Stereo::kAnaglyph)) {
    applyViewport();
    applyScissor(true);
    applyColorMask();
    return;
  }
  // So must the viewport and scissor between targets that map them differently (the window,
  // a screen-sized framebuffer object, another one): GL keeps one viewport for all, which
  // the program set in its own numbers.
  if (cfg_.scale_offscreen) {
    const int m1 = drawMapping(draw_fb_, &s1);
    if (m0 != m1 || (m0 == 2 && !(s0 == s1))) {
      applyViewport();
      applyScissor(false);
    }
  }
}

void WallView::onEnable(uint32_t cap, bool on) {
  if (cap == kScissorTest) {
    app_scissor_on_ = on;
    app_scissor_on_indexed_.clear();  // every index's
    if (draw_fb_ == 0 && split()) {
      applyScissor(false);  // the eye's half stays scissored, within the program's rectangles
      return;
    }
  }
  if (auto fn = on ? enable_ : disable_) fn(cap);
}

void WallView::onColorMask(bool r, bool g, bool b, bool a) {
  app_mask_ = {r, g, b, a};
  applyColorMask();
}

void WallView::onBlit(const int src[4], const int dst[4], uint32_t mask, uint32_t filter) {
  if (!blit_) return;
  int s[4] = {src[0], src[1], src[2], src[3]}, d[4] = {dst[0], dst[1], dst[2], dst[3]};
  mapBlit(s, read_fb_, d, draw_fb_);
  blit_(s[0], s[1], s[2], s[3], d[0], d[1], d[2], d[3], mask, filter);
}

void WallView::onBlitNamed(uint32_t read, uint32_t draw, const int src[4], const int dst[4],
                           uint32_t mask, uint32_t filter) {
  if (!blit_named_) return;
  // The framebuffers are named, not bound: each rectangle maps by its own framebuffer's
  // mapping, as glBlitFramebuffer's do by the bound ones'.
  int s[4] = {src[0], src[1], src[2], src[3]}, d[4] = {dst[0], dst[1], dst[2], dst[3]};
  mapBlit(s, read, d, draw);
  blit_named_(read, draw, s[0], s[1], s[2], s[3], d[0], d[1], d[2], d[3], mask, filter);
}

void WallView::mapBlit(int s[4], uint32_t read, int d[4], uint32_t draw) const {
  // A rectangle on the window (framebuffer 0) maps like a viewport, into the eye's part of
  // the wall: the destination of a blit onto the window, and the source of a blit from it
  // (a program copying what it drew, to sample it in a later pass, must get the pixels the
  // wall drew there, not the wall's lower-left corner at the master's size). On a framebuffer
  // object of screen-sized images it maps by their scale; other framebuffer objects keep the
  // program's numbers. A mirrored rectangle stays mirrored.
  auto map = [&](int r[4], uint32_t fb) {
    std::optional<ScreenTargets::Scale> sc;
    if (fb == 0 ? master_w_ <= 0 : !(sc = fbScale(fb))) return;
    int x0 = std::min(r[0], r[2]), x1 = std::max(r[0], r[2]);
    int y0 = std::min(r[1], r[3]), y1 = std::max(r[1], r[3]);
    const cave::Rect in{x0, y0, x1 - x0, y1 - y0};
    cave::Rect m =
        sc ? ScreenTargets::map(in, *sc) : cave::mapViewport(in, master_w_, master_h_, area());
    const bool flip_x = r[0] > r[2], flip_y = r[1] > r[3];
    r[0] = m.x, r[1] = m.y, r[2] = m.x + m.width, r[3] = m.y + m.height;
    if (flip_x) std::swap(r[0], r[2]);
    if (flip_y) std::swap(r[1], r[3]);
  };
  map(s, read);
  map(d, draw);
}

ScreenTargets::Sizes WallView::screenSizes() const {
  const cave::Rect a = area();
  return {master_w_, master_h_, window_viewport_.width, window_viewport_.height, a.width, a.height};
}

void WallView::onTexImage(uint32_t target, uint32_t texture, int level, int* w, int* h,
                          const ScreenTargets::Format& format, bool no_data) {
  if (texture != 0) {  // glTextureStorage2D*: also 1D arrays, rectangles, cube maps
    constexpr uint32_t kTextureTarget = 0x1006;
    int t = 0;
    if (get_texture_parameteriv_) get_texture_parameteriv_(texture, kTextureTarget, &t);
    target = static_cast<uint32_t>(t);
  }
  if (target != kTexture2D && target != kTexture2DMultisample) return;
  const uint32_t tex = texture ? texture : boundTexture(target);
  if (no_data && !format.immutable && get_integerv_) {
    int unpack = 0;  // with a pixel unpack buffer bound, a null pointer is offset 0 in it
    get_integerv_(kPixelUnpackBufferBinding, &unpack);
    no_data = unpack == 0;
  }
  ScreenTargets::Scale before;
  const int m0 = drawMapping(draw_fb_, &before);
  auto [nw, nh] =
      screen_.allocate({Kind::kTexture, tex, level, *w, *h, no_data, format}, screenSizes());
  *w = nw, *h = nh;
  refreshMapping(m0, before);
}

void WallView::onRenderbufferStorage(uint32_t rb, int* w, int* h) {
  constexpr uint32_t kRenderbufferBinding = 0x8CA7;
  if (rb == 0 && get_integerv_) {
    int b = 0;
    get_integerv_(kRenderbufferBinding, &b);
    rb = static_cast<uint32_t>(b);
  }
  ScreenTargets::Scale before;
  const int m0 = drawMapping(draw_fb_, &before);
  auto [nw, nh] = screen_.allocate({Kind::kRenderbuffer, rb, 0, *w, *h, true, {}}, screenSizes());
  *w = nw, *h = nh;
  refreshMapping(m0, before);
}

void WallView::refreshMapping(int before, const ScreenTargets::Scale& scale) {
  // The bound framebuffer object's images changed scale: its viewport and scissor follow.
  ScreenTargets::Scale now;
  const int m = drawMapping(draw_fb_, &now);
  if (draw_fb_ != 0 && (m != before || (m == 2 && !(now == scale)))) {
    applyViewport();
    applyScissor(false);
  }
}

void WallView::restoring(bool on) {
  if (on)
    screen_.beginRestore();
  else
    screen_.endRestore();
}

bool WallView::onTexSubImage(uint32_t target, int level, int x, int y, int w, int h,
                             uint32_t format, uint32_t type, const void* pixels) {
  // Pixels uploaded into a scaled texture: it holds data, not a screen-sized pass, and goes
  // back to the master's size (what the pass rendered into it so far is lost; immutable
  // textures cannot be re-specified and stay scaled). While the journal is replayed, the
  // master's read-back of a render target instead goes onto the wall's image, resampled.
  if (target != kTexture2D || screen_.empty()) return false;
  const uint32_t tex = boundTexture(target);
  auto fmt = screen_.formatOf(tex);
  auto sc = screen_.scaleOf(Kind::kTexture, tex);
  if (!fmt || !sc) return false;
  if (screen_.restoring() && cfg_.scale_offscreen) {
    if (auto at = screen_.restoreUpload(tex, level, x, y, w, h)) {
      if (uploadResampled(tex, level, *at, fmt->internal, format, type, pixels)) {
        ++offscreen_restored_;
        return true;
      }
    }
  }
  if (fmt->immutable || !tex_image_2d_) return false;
  ScreenTargets::Scale before;
  const int m0 = drawMapping(draw_fb_, &before);
  int unpack = 0;
  if (get_integerv_) get_integerv_(kPixelUnpackBufferBinding, &unpack);
  if (unpack && bind_buffer_) bind_buffer_(kPixelUnpackBuffer, 0);
  const int internal = static_cast<int>(fmt->internal);
  tex_image_2d_(kTexture2D, 0, internal, sc->master_w, sc->master_h, 0, fmt->format, fmt->type,
                nullptr);
  if (level > 0 && level < 31)
    tex_image_2d_(kTexture2D, level, internal, std::max(1, sc->master_w >> level),
                  std::max(1, sc->master_h >> level), 0, fmt->format, fmt->type, nullptr);
  if (unpack && bind_buffer_) bind_buffer_(kPixelUnpackBuffer, static_cast<uint32_t>(unpack));
  screen_.forget(Kind::kTexture, tex);
  ++offscreen_unscaled_;
  refreshMapping(m0, before);
  return false;
}

bool WallView::uploadResampled(uint32_t texture, int level, const ScreenTargets::Scale& at,
                               uint32_t internal, uint32_t format, uint32_t type,
                               const void* pixels) {
  auto bind_fb = bind_fb_ ? bind_fb_ : bind_fb_ext_;
  if (!gen_textures_ || !delete_textures_ || !bind_texture_ || !gen_framebuffers_ ||
      !delete_framebuffers_ || !framebuffer_texture_2d_ || !check_framebuffer_status_ ||
      !tex_image_2d_ || !blit_ || !bind_fb || !get_integerv_ || !enable_ || !disable_)
    return false;
  // What the blit copies, by the pixels' transfer format: depth, depth-stencil and stencil
  // images through their attachment (nearest, as GL requires), integer colour nearest (GL
  // refuses linear), other colour bilinear.
  constexpr uint32_t kColor0 = 0x8CE0, kNearest = 0x2600, kLinear = 0x2601, kNone = 0;
  uint32_t attachment = kColor0, mask = 0x4000, filter = kLinear;
  switch (format) {
    case 0x1902:  // DEPTH_COMPONENT
      attachment = 0x8D00, mask = 0x100, filter = kNearest;
      break;
    case 0x84F9:  // DEPTH_STENCIL
      attachment = 0x821A, mask = 0x500, filter = kNearest;
      break;
    case 0x1901:  // STENCIL_INDEX
      attachment = 0x8D20, mask = 0x400, filter = kNearest;
      break;
    case 0x8D94:  // RED_INTEGER, GREEN, BLUE, ALPHA, RGB, RGBA, BGR, BGRA_INTEGER
    case 0x8D95:
    case 0x8D96:
    case 0x8D97:
    case 0x8D98:
    case 0x8D99:
    case 0x8D9A:
    case 0x8D9B:
    case 0x8228:  // RG_INTEGER
      filter = kNearest;
      break;
    default:
      break;
  }
  constexpr uint32_t kReadBinding = 0x8CAA, kDrawBinding = 0x8CA6, kSrgb = 0x8DB9,
                     kComplete = 0x8CD5;
  int was_read = 0, was_draw = 0, scissor = 0, srgb = 0;
  get_integerv_(kReadBinding, &was_read);
  get_integerv_(kDrawBinding, &was_draw);
  get_integerv_(kScissorTest, &scissor);
  get_integerv_(kSrgb, &srgb);
  // The master's pixels into a texture of their own size (the unpack state and any pixel
  // unpack buffer apply as to the upload they replace), the texture bound again after.
  uint32_t src = 0, fb[2] = {0, 0};
  gen_textures_(1, &src);
  gen_framebuffers_(2, fb);
  bind_texture_(kTexture2D, src);
  tex_image_2d_(kTexture2D, 0, static_cast<int>(internal), at.master_w, at.master_h, 0, format,
                type, pixels);
  bind_texture_(kTexture2D, texture);
  const bool colour = attachment == kColor0;
  bind_fb(kReadFramebuffer, fb[0]);
  framebuffer_texture_2d_(kReadFramebuffer, attachment, kTexture2D, src, 0);
  if (read_buffer_) read_buffer_(colour ? kColor0 : kNone);
  bind_fb(kDrawFramebuffer, fb[1]);
  framebuffer_texture_2d_(kDrawFramebuffer, attachment, kTexture2D, texture, level);
  if (draw_buffer_) draw_buffer_(colour ? kColor0 : kNone);
  const bool ok = check_framebuffer_status_(kReadFramebuffer) == kComplete &&
                  check_framebuffer_status_(kDrawFramebuffer) == kComplete;
  if (ok) {
    // A blit is scissored by index 0 alone: its test off and on again (glEnable would turn on
    // every index's).
    if (scissor) disablei_ ? disablei_(kScissorTest, 0) : disable_(kScissorTest);
    if (srgb) disable_(kSrgb);
    blit_(0, 0, at.master_w, at.master_h, 0, 0, at.wall_w, at.wall_h, mask, filter);
    if (scissor) enablei_ ? enablei_(kScissorTest, 0) : enable_(kScissorTest);
    if (srgb) enable_(kSrgb);
  }
  bind_fb(kReadFramebuffer, static_cast<uint32_t>(was_read));
  bind_fb(kDrawFramebuffer, static_cast<uint32_t>(was_draw));
  delete_framebuffers_(2, fb);
  delete_textures_(1, &src);
  return ok;
}

void WallView::onAttach(uint32_t target, uint32_t fbo, bool dsa, uint32_t attachment,
                        ScreenTargets::Kind kind, uint32_t name) {
  const uint32_t fb = dsa ? fbo : (target == kReadFramebuffer ? read_fb_ : draw_fb_);
  ScreenTargets::Scale before;
  const int m0 = drawMapping(draw_fb_, &before);
  screen_.attach(fb, attachment, kind, name);
  refreshMapping(m0, before);
}

void WallView::onDelete(ScreenTargets::Kind kind, int n, const uint32_t* names, bool framebuffers) {
  if (!names) return;
  ScreenTargets::Scale before;
  const int m0 = drawMapping(draw_fb_, &before);
  for (int i = 0; i < n; ++i) {
    if (!framebuffers) {
      screen_.forget(kind, names[i]);
      continue;
    }
    screen_.forgetFramebuffer(names[i]);
    // Deleting a bound framebuffer object binds the window in its place.
    if (names[i] != 0 && names[i] == draw_fb_) draw_fb_ = 0;
    if (names[i] != 0 && names[i] == read_fb_) read_fb_ = 0;
  }
  ScreenTargets::Scale now;
  const int m = drawMapping(draw_fb_, &now);
  if (m != m0 || (m == 2 && !(now == before))) {
    applyViewport();
    applyScissor(true);
    applyColorMask();
  }
}

void WallView::onCopyTexSubImage(uint32_t target, int level, int xoff, int yoff, int x, int y,
                                 int w, int h) {
  // Into a scaled texture, from the window or a screen-sized framebuffer object: the wall's
  // pixels of the program's rectangle, at the texture's scale. Otherwise the program's numbers.
  if (target == kTexture2D && level == 0 && !screen_.empty()) {
    if (auto sc = screen_.scaleOf(Kind::kTexture, boundTexture(target))) {
      cave::Rect src{x, y, w, h};
      if (mapRead(&src)) {
        const cave::Rect d = ScreenTargets::map({xoff, yoff, w, h}, *sc);
        if (copy_tex_sub_image_2d_)
          copy_tex_sub_image_2d_(target, level, d.x, d.y, src.x, src.y,
                                 std::min(src.width, d.width), std::min(src.height, d.height));
        return;
      }
    }
  }
  if (copy_tex_sub_image_2d_) copy_tex_sub_image_2d_(target, level, xoff, yoff, x, y, w, h);
}

void WallView::onCopyTexImage(uint32_t target, int level, uint32_t internal, int x, int y, int w,
                              int h, int border) {
  // A copy of the frame at the window's size into a new texture: allocated at the wall's, from
  // the wall's pixels (the source must map: the window or a screen-sized framebuffer object).
  if (target == kTexture2D) {
    cave::Rect src{x, y, w, h};
    const bool maps = mapRead(&src);
    ScreenTargets::Scale before;
    const int m0 = drawMapping(draw_fb_, &before);
    constexpr uint32_t kRgba = 0x1908, kUnsignedByte = 0x1401;
    auto [nw, nh] = screen_.allocate({Kind::kTexture,
                                      boundTexture(target),
                                      level,
                                      w,
                                      h,
                                      maps && level == 0,
                                      {internal, kRgba, kUnsignedByte, false}},
                                     screenSizes());
    refreshMapping(m0, before);
    if (nw != w || nh != h) {
      if (copy_tex_image_2d_)
        copy_tex_image_2d_(target, level, internal, src.x, src.y, nw, nh, border);
      return;
    }
  }
  if (copy_tex_image_2d_) copy_tex_image_2d_(target, level, internal, x, y, w, h, border);
}

void WallView::onCamera(const float* view, const float* projection) {
  told_view_ = fromFloats(view);
  told_projection_ = fromFloats(projection);
}

void WallView::onUseProgram(uint32_t program) {
  program_ = program;
  if (use_program_) use_program_(program);
}

void WallView::onLinkProgram(uint32_t program) {
  if (link_program_) link_program_(program);
  // Linking gives new locations and resets the uniforms.
  programs_.erase(program);
  for (auto it = uploads_.begin(); it != uploads_.end();)
    it = it->first.first == program ? uploads_.erase(it) : std::next(it);
}

WallView::Role WallView::roleOf(uint32_t program, int location) {
  if (program == 0 || location < 0) return Role::kNone;
  ProgramInfo& info = programs_[program];
  if (!info.scanned) {
    info.scanned = true;
    constexpr uint32_t kActiveUniforms = 0x8B86, kFloatMat4 = 0x8B5C;
    int count = 0;
    if (get_programiv_ && get_active_uniform_ && get_uniform_location_)
      get_programiv_(program, kActiveUniforms, &count);
    bool named = false;
    for (int i = 0; i < count && i < 4096; ++i) {
      char name[256];
      int len = 0, size = 0;
      uint32_t type = 0;
      get_active_uniform_(program, static_cast<uint32_t>(i), sizeof name, &len, &size, &type, name);
      if (type != kFloatMat4 || len <= 0) continue;
      std::string n(name, static_cast<size_t>(std::min<int>(len, sizeof name - 1)));
      if (n.size() > 3 && n.compare(n.size() - 3, 3, "[0]") == 0) n.resize(n.size() - 3);
      Role role = Role::kShape;
      for (const auto& g : cfg_.program.mvp_uniforms)
        if (cave::globMatch(g, n)) role = Role::kMvp;
      if (role == Role::kShape)
        for (const auto& g : cfg_.program.projection_uniforms)
          if (cave::globMatch(g, n)) role = Role::kProjection;
      named = named || role != Role::kShape;
      int loc = get_uniform_location_(program, n.c_str());
      if (loc >= 0) info.roles.push_back({loc, role});
    }
    // Judging a matrix by its shape only where no name says which is the camera: a named
    // program's other perspective matrices (a light's, for shadows) are not the camera.
    if (named)
      for (auto& r : info.roles)
        if (r.second == Role::kShape) r.second = Role::kNone;
  }
  for (const auto& [loc, role] : info.roles)
    if (loc == location) return role;
  return Role::kNone;
}

glm::dmat4 WallView::substitute(Role role, const glm::dmat4& value, bool* changed) {
  *changed = false;
  if (role == Role::kProjection || role == Role::kShape) {
    if (classifyProjection(value) != ProjectionKind::kPerspective) return value;  // 2D passes
    learnt_projection_ = value;
    *changed = true;
    return wall_clip_;
  }
  if (role != Role::kMvp) return value;
  // value = P_app · MV: the wall's view of the same model-view is wall_clip · P_app⁻¹ · value.
  std::optional<glm::dmat4> p;
  if (told_projection_) {
    p = told_projection_;
  } else if (cfg_.program.has_projection && master_w_ > 0 && master_h_ > 0) {
    p = glm::perspective(glm::radians(cfg_.program.fov_y_deg), double(master_w_) / master_h_,
                         cfg_.program.near, cfg_.program.far);
  } else if (tracker_.projectionKind() == ProjectionKind::kPerspective) {
    p = tracker_.current(MatrixMode::kProjection);
  } else {
    p = learnt_projection_;
  }
  if (!p) {
    ++mvp_unreprojected_;
    if (!mvp_warned_) {
      mvp_warned_ = true;
      std::fprintf(stderr,
                   "wall %s: a combined model-view-projection uniform, but the program's own "
                   "projection is unknown: drawn with the program's camera (set "
                   "program.projection in the CAVE config)\n",
                   cfg_.wall.name.c_str());
    }
    return value;
  }
  *changed = true;
  return wall_clip_ * glm::inverse(*p) * value;
}

void WallView::upload(uint32_t program, int location, const glm::dmat4& m) {
  float f[16];
  for (int i = 0; i < 16; ++i) f[i] = static_cast<float>(glm::value_ptr(m)[i]);
  if (program_uniform_m4_) {
    program_uniform_m4_(program, location, 1, 0, f);
  } else if (program == program_ && uniform_m4_) {
    uniform_m4_(location, 1, 0, f);
  } else if (use_program_ && uniform_m4_) {
    use_program_(program);
    uniform_m4_(location, 1, 0, f);
    use_program_(program_);
  }
}

void WallView::onUniformMatrix4(uint32_t program, int location, int count, bool transpose,
                                const float* value, bool dsa) {
  uint32_t p = dsa ? program : program_;
  Role role = count == 1 && value ? roleOf(p, location) : Role::kNone;
  if (role != Role::kNone) {
    glm::dmat4 v = fromFloats(value);
    if (transpose) v = glm::transpose(v);
    bool changed = false;
    glm::dmat4 out = substitute(role, v, &changed);
    if (changed) {
      uploads_[{p, location}] = {role, v};
      ++uniforms_substituted_;
      if (dsa || p == program_) {
        float f[16];
        for (int i = 0; i < 16; ++i) f[i] = static_cast<float>(glm::value_ptr(out)[i]);
        if (dsa && program_uniform_m4_)
          program_uniform_m4_(p, location, 1, 0, f);
        else if (!dsa && uniform_m4_)
          uniform_m4_(location, 1, 0, f);
        return;
      }
    } else {
      uploads_.erase({p, location});
    }
  }
  if (dsa) {
    if (program_uniform_m4_) program_uniform_m4_(program, location, count, transpose, value);
  } else if (uniform_m4_) {
    uniform_m4_(location, count, transpose, value);
  }
}

void WallView::reapplyUniforms() {
  for (auto it = uploads_.begin(); it != uploads_.end();) {
    auto [program, location] = it->first;
    if (is_program_ && !is_program_(program)) {  // deleted since
      it = uploads_.erase(it);
      continue;
    }
    bool changed = false;
    glm::dmat4 out = substitute(it->second.role, it->second.value, &changed);
    if (changed) upload(program, location, out);
    ++it;
  }
}

}  // namespace glcave::slave
