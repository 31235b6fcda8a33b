// A wall's view of a fixed-function program's frames (CAVE issue): the replayer's matrix,
// viewport and scissor calls are routed through here, so the program's perspective
// projection becomes the wall's head-tracked off-axis one (Kooima) for one eye, and its
// viewports on the default framebuffer map onto the wall's resolution. Everything else
// replays unchanged.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "common/cave_config.h"
#include "common/stereo.h"
#include "common/tracking.h"
#include "slave/matrix_tracker.h"

namespace glcave::slave {

struct WallViewConfig {
  cave::Wall wall;
  cave::Eye eye = cave::Eye::kCentre;
  double eye_separation = 0.065;
  double near = 0.05, far = 1000;
  glm::dvec3 world_origin{0, 0, 0};
  double world_scale = 1;
};

class WallView {
 public:
  // `real` resolves the display's GL; the view keeps the entry points it forwards to.
  WallView(WallViewConfig config, std::function<void*(const char*)> real);
  ~WallView();

  // The resolver the replayer should use: the wall's interceptors for the matrix, viewport,
  // scissor and framebuffer-binding calls, the display's GL for the rest.
  void* resolve(const char* name);

  // Start of a frame: the head pose from FrameBegin. Computes the eye's projection; when the
  // eye is in the wall's plane or behind it, the frame draws nothing on this wall (every
  // vertex is clipped; objects are still created) and frames_hidden() counts it.
  void beginFrame(const tracking::Pose& head);
  // The master's drawable size (viewports are mapped from it).
  void masterSize(int width, int height);

  uint64_t framesHidden() const { return frames_hidden_; }
  const MatrixTracker& tracker() const { return tracker_; }
  const WallViewConfig& config() const { return cfg_; }

  // ---- called by the interceptors (one WallView is current per thread)
  void onMatrixMode(uint32_t mode);
  void onMatrixOp(const std::function<void(MatrixTracker&)>& op);
  void onPush();
  void onPop();
  void onViewport(int x, int y, int w, int h, bool scissor);
  void onBindFramebuffer(uint32_t target, uint32_t fb);

 private:
  void load();  // GL's current matrix := what the wall wants for the tracker's top

  WallViewConfig cfg_;
  std::function<void*(const char*)> real_;
  MatrixTracker tracker_;
  glm::dmat4 wall_clip_{1.0};
  bool hidden_ = false;
  uint64_t frames_hidden_ = 0;
  int master_w_ = 0, master_h_ = 0;
  uint32_t draw_fb_ = 0;  // the program's (master) draw framebuffer name; 0 = the window
  // Real entry points.
  void (*matrix_mode_)(uint32_t) = nullptr;
  void (*load_matrixd_)(const double*) = nullptr;
  void (*push_)() = nullptr;
  void (*pop_)() = nullptr;
  void (*viewport_)(int, int, int, int) = nullptr;
  void (*scissor_)(int, int, int, int) = nullptr;
  void (*bind_fb_)(uint32_t, uint32_t) = nullptr;
  void (*bind_fb_ext_)(uint32_t, uint32_t) = nullptr;
};

}  // namespace glcave::slave
