// A wall's view of a fixed-function program's frames (CAVE issue): the replayer's matrix,
// viewport and scissor calls are routed through here, so the program's perspective
// projection becomes the wall's head-tracked off-axis one (Kooima) for one eye, and its
// viewports on the default framebuffer map onto the wall's resolution. Everything else
// replays unchanged.
//
// Stereo inside one slave (side-by-side, top-bottom, anaglyph) replays each frame once per
// eye (beginPass): the view keeps the state it manages (matrix stacks, framebuffer binding,
// viewport, scissor, colour mask) as it was when the frame began and puts it back before the
// second eye's pass, confines the default framebuffer's drawing and clears to the eye's half
// with the scissor, and masks the colour channels for anaglyph. Framebuffer objects keep the
// program's own viewport, scissor and mask.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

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
  cave::ProgramCamera program;  // how shader programs' camera uniforms are found
};

// The view of wall `wall_name` in a CAVE config for `eye` ("left", "right", "centre"); nullopt
// with a one-line *error naming what is wrong.
std::optional<WallViewConfig> wallViewFromConfig(const cave::CaveConfig& cave,
                                                 const std::string& wall_name,
                                                 const std::string& eye, std::string* error);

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
  void beginFrame(const tracking::Pose& head) { beginPass(head, cfg_.eye, 0); }
  // Pass `index` of a frame replayed once per eye: pass 0 records the managed state, later
  // passes restore it, then the eye's projection, viewport, scissor and mask are applied.
  void beginPass(const tracking::Pose& head, cave::Eye eye, int index);
  // The eyes this wall renders in one slave: the configured eye when it is not the centre
  // (one slave per eye), both for side-by-side, top-bottom and anaglyph, else the centre.
  std::vector<cave::Eye> passEyes() const;
  // The master's drawable size (viewports are mapped from it).
  void masterSize(int width, int height);

  // The operator's stereo switch (FrameBegin's stereo override), before a frame's passes:
  // nullopt puts back the configured mode. A wall one slave draws takes the mode (mono,
  // side-by-side, top-bottom, anaglyph); a slave of one eye (separate, or quad-buffer on
  // headless slaves) draws the centre eye for mono and keeps its eye otherwise; a quad-buffer
  // window keeps its mode. True when what this wall draws changed.
  bool setStereo(std::optional<cave::Stereo> mode);
  // Whether a stereo switch can give this wall more passes than it has (the replay then
  // needs its pass-name bookkeeping from the start).
  bool switchable() const {
    return configured_eye_ == cave::Eye::kCentre && configured_stereo_ != cave::Stereo::kQuadBuffer;
  }

  uint64_t framesHidden() const { return frames_hidden_; }
  // Shader programs: mat4 uniform uploads replaced by the wall's (projection) or reprojected
  // (combined model-view-projection), and combined ones left alone for want of the program's
  // projection.
  uint64_t uniformsSubstituted() const { return uniforms_substituted_; }
  uint64_t mvpNotReprojected() const { return mvp_unreprojected_; }
  const MatrixTracker& tracker() const { return tracker_; }
  const WallViewConfig& config() const { return cfg_; }

  // ---- called by the interceptors (one WallView is current per thread)
  void onMatrixMode(uint32_t mode);
  void onMatrixOp(const std::function<void(MatrixTracker&)>& op);
  void onPush();
  void onPop();
  void onViewport(int x, int y, int w, int h, bool scissor);
  void onBindFramebuffer(uint32_t target, uint32_t fb);
  void onEnable(uint32_t cap, bool on);
  void onColorMask(bool r, bool g, bool b, bool a);
  void onBlit(const int src[4], const int dst[4], uint32_t mask, uint32_t filter);
  // glcaveCameraMatrices: the program's own projection, which then reprojects combined
  // matrices before anything the config says.
  void onCamera(const float* view, const float* projection);
  void onUseProgram(uint32_t program);
  void onLinkProgram(uint32_t program);
  // glUniformMatrix4fv (program 0: the current one) and glProgramUniformMatrix4fv.
  void onUniformMatrix4(uint32_t program, int location, int count, bool transpose,
                        const float* value, bool dsa);

 private:
  void load();  // GL's current matrix := what the wall wants for the tracker's top
  // The eye's part of the wall and whether it is less than the whole wall.
  cave::Rect area() const;
  bool split() const;
  // GL's viewport, scissor (rectangle and enable) and colour mask := what the program set,
  // as the wall and the current eye want it on the bound framebuffer.
  void applyViewport();
  void applyScissor(bool set_enable);
  void applyColorMask();

  // Shader programs' camera uniforms.
  enum class Role { kNone, kProjection, kMvp, kShape };
  Role roleOf(uint32_t program, int location);
  // What the wall uploads for a program's mat4 of this role and value.
  glm::dmat4 substitute(Role role, const glm::dmat4& value, bool* changed);
  void upload(uint32_t program, int location, const glm::dmat4& m);
  void reapplyUniforms();  // this pass's eye for every camera uniform the program has set
  struct ProgramInfo {
    bool scanned = false;
    std::vector<std::pair<int, Role>> roles;  // location -> role, mat4 uniforms only
  };
  std::unordered_map<uint32_t, ProgramInfo> programs_;
  uint32_t program_ = 0;  // current
  struct Upload {
    Role role;
    glm::dmat4 value;  // the program's own
  };
  std::map<std::pair<uint32_t, int>, Upload> uploads_;
  std::optional<glm::dmat4> learnt_projection_;  // the program's, seen in the stream
  std::optional<glm::dmat4> told_projection_;    // the program's, from glcaveCameraMatrices
  glm::dmat4 told_view_{1.0};
  uint64_t uniforms_substituted_ = 0, mvp_unreprojected_ = 0;
  bool mvp_warned_ = false;

  // What the program set (its own numbers), kept across the frame's passes.
  struct Managed {
    MatrixTracker tracker;
    uint32_t draw_fb = 0, read_fb = 0;
    bool has_viewport = false, has_scissor = false;
    cave::Rect viewport, scissor;
    bool scissor_on = false;
    std::array<bool, 4> color_mask{true, true, true, true};
  };
  Managed frame_start_;
  cave::Eye eye_ = cave::Eye::kCentre;  // of the current pass
  int pass_ = 0;

  WallViewConfig cfg_;
  std::function<void*(const char*)> real_;
  MatrixTracker tracker_;
  uint32_t read_fb_ = 0;
  bool has_viewport_ = false, has_scissor_ = false;
  cave::Rect app_viewport_, app_scissor_;
  bool app_scissor_on_ = false;
  std::array<bool, 4> app_mask_{true, true, true, true};
  glm::dmat4 wall_clip_{1.0};
  bool hidden_ = false;
  uint64_t frames_hidden_ = 0;
  cave::Stereo configured_stereo_;
  cave::Eye configured_eye_;
  bool reapply_ = false;  // the mode changed: the next frame sets viewport, scissor, mask anew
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
  void (*enable_)(uint32_t) = nullptr;
  void (*disable_)(uint32_t) = nullptr;
  void (*color_mask_)(uint8_t, uint8_t, uint8_t, uint8_t) = nullptr;
  void (*blit_)(int, int, int, int, int, int, int, int, uint32_t, uint32_t) = nullptr;
  void (*use_program_)(uint32_t) = nullptr;
  void (*link_program_)(uint32_t) = nullptr;
  void (*uniform_m4_)(int, int, uint8_t, const float*) = nullptr;
  void (*program_uniform_m4_)(uint32_t, int, int, uint8_t, const float*) = nullptr;
  void (*get_programiv_)(uint32_t, uint32_t, int*) = nullptr;
  void (*get_active_uniform_)(uint32_t, uint32_t, int, int*, int*, uint32_t*, char*) = nullptr;
  int (*get_uniform_location_)(uint32_t, const char*) = nullptr;
  uint8_t (*is_program_)(uint32_t) = nullptr;
};

}  // namespace glcave::slave
