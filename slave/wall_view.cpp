#include "slave/wall_view.h"

#include <glm/gtc/type_ptr.hpp>

#include <cstring>

namespace glcave::slave {
namespace {

thread_local WallView* g_view = nullptr;

// GL enums used here.
constexpr uint32_t kModelView = 0x1700, kProjection = 0x1701, kTexture = 0x1702;
constexpr uint32_t kFramebuffer = 0x8D40, kDrawFramebuffer = 0x8CA9;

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
};

template <class F>
F get(const std::function<void*(const char*)>& real, const char* name) {
  return reinterpret_cast<F>(real(name));
}

}  // namespace

WallView::WallView(WallViewConfig config, std::function<void*(const char*)> real)
    : cfg_(std::move(config)), real_(std::move(real)) {
  matrix_mode_ = get<decltype(matrix_mode_)>(real_, "glMatrixMode");
  load_matrixd_ = get<decltype(load_matrixd_)>(real_, "glLoadMatrixd");
  push_ = get<decltype(push_)>(real_, "glPushMatrix");
  pop_ = get<decltype(pop_)>(real_, "glPopMatrix");
  viewport_ = get<decltype(viewport_)>(real_, "glViewport");
  scissor_ = get<decltype(scissor_)>(real_, "glScissor");
  bind_fb_ = get<decltype(bind_fb_)>(real_, "glBindFramebuffer");
  bind_fb_ext_ = get<decltype(bind_fb_ext_)>(real_, "glBindFramebufferEXT");
  g_view = this;
}

WallView::~WallView() {
  if (g_view == this) g_view = nullptr;
}

void* WallView::resolve(const char* name) {
  for (const auto& e : kIntercepted)
    if (std::strcmp(e.name, name) == 0) return e.fn;
  return real_(name);
}

void WallView::beginFrame(const tracking::Pose& head) {
  glm::dvec3 eye = cave::eyePosition(head, cfg_.eye, cfg_.eye_separation);
  if (cfg_.wall.mount == cave::Mount::kHead) {
    // An HMD's screens move with the head: express the eye in head space.
    eye = glm::inverse(head.orientation) * (eye - head.position);
  }
  auto p = cave::projectionFor(cfg_.wall.screen, cfg_.wall.basis, eye, cfg_.near, cfg_.far);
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
  // this frame's head.
  if (tracker_.projectionKind() == ProjectionKind::kPerspective && matrix_mode_ && load_matrixd_) {
    matrix_mode_(kProjection);
    load_matrixd_(glm::value_ptr(tracker_.projectionForWall(wall_clip_)));
    matrix_mode_(tracker_.mode() == MatrixMode::kModelView
                     ? kModelView
                     : (tracker_.mode() == MatrixMode::kProjection ? kProjection : kTexture));
  }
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
  auto fn = scissor ? scissor_ : viewport_;
  if (!fn) return;
  if (draw_fb_ != 0 || master_w_ <= 0) {  // framebuffer objects keep the program's numbers
    fn(x, y, w, h);
    return;
  }
  cave::Rect area = cave::eyeArea(cfg_.wall.stereo, cfg_.eye, cfg_.wall.width, cfg_.wall.height);
  cave::Rect r = cave::mapViewport({x, y, w, h}, master_w_, master_h_, area);
  fn(r.x, r.y, r.width, r.height);
}

void WallView::onBindFramebuffer(uint32_t target, uint32_t fb) {
  if (target == kFramebuffer || target == kDrawFramebuffer) draw_fb_ = fb;
  auto fn = bind_fb_ ? bind_fb_ : bind_fb_ext_;
  if (fn) fn(target, fb);
}

}  // namespace glcave::slave
