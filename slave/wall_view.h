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
// program's own viewport, scissor and mask, except those of screen-sized images: on a wall of
// another size than the master's frame, a texture or renderbuffer the program allocates
// without pixels at its window's (or viewport's) size is allocated at the size the wall gives
// that frame, and the viewport, scissor and copy rectangles on a framebuffer object of such
// images are scaled to it (slave/screen_targets.h; WallViewConfig::scale_offscreen).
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
#include "slave/screen_targets.h"

namespace glcave::slave {

struct WallViewConfig {
  cave::Wall wall;
  cave::Eye eye = cave::Eye::kCentre;
  double eye_separation = 0.065;
  double near = 0.05, far = 1000;
  glm::dvec3 world_origin{0, 0, 0};
  double world_scale = 1;
  cave::ProgramCamera program;  // how shader programs' camera uniforms are found
  // Screen-sized offscreen images at the wall's resolution (ScreenTargets); off with the
  // slave's --no-scale-offscreen or GLCAVE_SCALE_OFFSCREEN=0 (wallViewFromConfig reads it).
  bool scale_offscreen = true;
};

// The view of wall `wall_name` in a CAVE config for `eye` ("left", "right", "centre"); nullopt
// with a one-line *error naming what is wrong. scale_offscreen is false when the environment
// has GLCAVE_SCALE_OFFSCREEN=0.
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
  // Screen-sized offscreen images allocated at the wall's size, and those later put back at
  // the master's size because the program uploaded pixels into them.
  uint64_t offscreenScaled() const { return screen_.imagesScaled(); }
  uint64_t offscreenUnscaled() const { return offscreen_unscaled_; }
  // The master's state journal is being replayed (a late join or a restart, StreamReplay::
  // applyState): its read-back of a screen-sized render target's pixels (a whole-level upload
  // at the master's size, ScreenTargets::restoreUpload) is resampled onto the wall-sized image
  // (a blit through a texture of the master's size: bilinear for colour, nearest for depth,
  // stencil and integer images) instead of putting the image back at the master's size, so
  // a late wall draws the passes at its resolution as the walls that were there from the
  // start do. Renderbuffers need nothing: the journal blits their pixels into them, and the
  // blit's destination on a scaled one maps by its scale (nearest).
  void restoring(bool on);
  // Read-back levels resampled onto a wall-sized image (counted over the run).
  uint64_t offscreenRestored() const { return offscreen_restored_; }
  const WallViewConfig& config() const { return cfg_; }

  // ---- called by the interceptors (one WallView is current per thread)
  // The display's entry point for the interceptor table's `index`-th extra entry.
  void* real(size_t index) const { return index < reals_.size() ? reals_[index] : nullptr; }
  void onMatrixMode(uint32_t mode);
  void onMatrixOp(const std::function<void(MatrixTracker&)>& op);
  void onPush();
  void onPop();
  void onViewport(int x, int y, int w, int h, bool scissor);
  void onBindFramebuffer(uint32_t target, uint32_t fb);
  void onEnable(uint32_t cap, bool on);
  void onColorMask(bool r, bool g, bool b, bool a);
  void onBlit(const int src[4], const int dst[4], uint32_t mask, uint32_t filter);
  // glBlitNamedFramebuffer: the rectangles map by the named framebuffers (0: the window).
  void onBlitNamed(uint32_t read, uint32_t draw, const int src[4], const int dst[4], uint32_t mask,
                   uint32_t filter);
  // glViewportIndexedf(v)/glViewportArrayv and glScissorIndexed(v)/glScissorArrayv: each
  // index is mapped as glViewport / glScissor is on the bound draw framebuffer (the window's
  // eye area, a screen-sized framebuffer object's scale, else the program's numbers) and kept
  // until the next glViewport / glScissor, which sets every index.
  // Index 0 set alone is that index only (GL_VIEWPORT, GL_SCISSOR_BOX of index 0); the
  // GLES spellings (OES_viewport_array's ...OES, NV_viewport_array's ...NV) map alike, and
  // forward to the display's OES / NV function where it lacks the desktop one.
  void onViewportIndexed(uint32_t index, float x, float y, float w, float h);
  void onScissorIndexed(uint32_t index, int x, int y, int w, int h);
  // glEnablei / glDisablei (and glEnableiOES, EXT, NV, glEnableIndexedEXT): GL_SCISSOR_TEST
  // of one index is kept as glEnable's is (until the next glEnable / glDisable of it, which
  // sets every index): on the window of a wall split between eyes every index stays
  // scissored to the eye's part, within the index's own rectangle where its test is on;
  // elsewhere each index's test is the program's. Other capabilities pass through.
  void onEnableIndexed(uint32_t cap, uint32_t index, bool on);
  // Screen-sized images (ScreenTargets): allocations, attachments, deletions, copies.
  // `texture` 0: the one bound to `target` (2D, 2D multisample); `rb` 0: the bound one.
  void onTexImage(uint32_t target, uint32_t texture, int level, int* w, int* h,
                  const ScreenTargets::Format& format, bool no_data);
  void onRenderbufferStorage(uint32_t rb, int* w, int* h);
  // True when the upload was done here (resampled onto a scaled image, restoring above).
  bool onTexSubImage(uint32_t target, int level, int x, int y, int w, int h, uint32_t format,
                     uint32_t type, const void* pixels);
  void onAttach(uint32_t target, uint32_t fbo, bool dsa, uint32_t attachment,
                ScreenTargets::Kind kind, uint32_t name);
  void onDelete(ScreenTargets::Kind kind, int n, const uint32_t* names, bool framebuffers);
  void onCopyTexSubImage(uint32_t target, int level, int xoff, int yoff, int x, int y, int w,
                         int h);
  void onCopyTexImage(uint32_t target, int level, uint32_t internal, int x, int y, int w, int h,
                      int border);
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
  void applyViewport0();  // glViewport's (every index) only
  std::array<float, 4> mapViewportF(const std::array<float, 4>& v) const;
  cave::Rect mapScissor(const cave::Rect& r) const;
  uint32_t maxViewports();  // GL_MAX_VIEWPORTS, asked once (16 when GL does not say)
  // A blit's source (on framebuffer `read`) and destination (on `draw`) rectangles mapped.
  void mapBlit(int s[4], uint32_t read, int d[4], uint32_t draw) const;
  void applyScissor(bool set_enable);
  bool scissorOn(uint32_t index) const;  // the program's GL_SCISSOR_TEST of that index
  void applyColorMask();
  // The scale of the bound draw / read framebuffer object's screen-sized images (none for
  // the window and for other framebuffer objects), and a read rectangle mapped onto what the
  // wall drew: on the window by the eye's area, on such an object by its scale; false when
  // the read framebuffer keeps the program's numbers.
  std::optional<ScreenTargets::Scale> fbScale(uint32_t fb) const;
  bool mapRead(cave::Rect* r) const;
  // How viewports map on the draw framebuffer: 0 the program's numbers, 1 the window's
  // mapping, 2 a screen-sized framebuffer object's scale (in *scale).
  int drawMapping(uint32_t fb, ScreenTargets::Scale* scale) const;
  uint32_t boundTexture(uint32_t target) const;
  ScreenTargets::Sizes screenSizes() const;
  // After an image or attachment changed: re-applies the viewport and scissor when the
  // bound framebuffer object's mapping is no longer `before` (scale `scale`).
  void refreshMapping(int before, const ScreenTargets::Scale& scale);
  // Uploads w x h pixels (the master's size of the level, `at`) into a texture of the master's
  // size and blits them onto level `level` of `texture` (the wall's size of the level); every
  // binding and switch it touches is put back. False when GL lacks a call or a framebuffer is
  // incomplete (nothing uploaded).
  bool uploadResampled(uint32_t texture, int level, const ScreenTargets::Scale& at,
                       uint32_t internal, uint32_t format, uint32_t type, const void* pixels);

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
    std::map<uint32_t, std::array<float, 4>> viewports;
    std::map<uint32_t, cave::Rect> scissors;
    std::map<uint32_t, bool> scissor_on_indexed;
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
  // Viewport / scissor indices the program set one by one since its last glViewport /
  // glScissor (its numbers).
  std::map<uint32_t, std::array<float, 4>> app_viewports_;
  std::map<uint32_t, cave::Rect> app_scissors_;
  // GL_SCISSOR_TEST of the indices the program enabled or disabled one by one since its last
  // glEnable / glDisable of it (app_scissor_on_ for the others).
  std::map<uint32_t, bool> app_scissor_on_indexed_;
  uint32_t max_viewports_ = 0;
  glm::dmat4 wall_clip_{1.0};
  bool hidden_ = false;
  uint64_t frames_hidden_ = 0;
  cave::Stereo configured_stereo_;
  cave::Eye configured_eye_;
  bool reapply_ = false;  // the mode changed: the next frame sets viewport, scissor, mask anew
  int master_w_ = 0, master_h_ = 0;
  uint32_t draw_fb_ = 0;  // the program's (master) draw framebuffer name; 0 = the window
  ScreenTargets screen_;
  cave::Rect window_viewport_;  // the program's last viewport on its window (0 x 0: none)
  uint64_t offscreen_unscaled_ = 0;
  uint64_t offscreen_restored_ = 0;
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
  void (*blit_named_)(uint32_t, uint32_t, int, int, int, int, int, int, int, int, uint32_t,
                      uint32_t) = nullptr;
  void (*viewport_indexed_)(uint32_t, float, float, float, float) = nullptr;
  void (*scissor_indexed_)(uint32_t, int, int, int, int) = nullptr;
  void (*enablei_)(uint32_t, uint32_t) = nullptr;
  void (*disablei_)(uint32_t, uint32_t) = nullptr;
  void (*use_program_)(uint32_t) = nullptr;
  void (*link_program_)(uint32_t) = nullptr;
  void (*uniform_m4_)(int, int, uint8_t, const float*) = nullptr;
  void (*program_uniform_m4_)(uint32_t, int, int, uint8_t, const float*) = nullptr;
  void (*get_programiv_)(uint32_t, uint32_t, int*) = nullptr;
  void (*get_active_uniform_)(uint32_t, uint32_t, int, int*, int*, uint32_t*, char*) = nullptr;
  int (*get_uniform_location_)(uint32_t, const char*) = nullptr;
  uint8_t (*is_program_)(uint32_t) = nullptr;
  std::vector<void*> reals_;  // the display's functions the screen-sized interceptors wrap
  void (*get_integerv_)(uint32_t, int*) = nullptr;
  void (*bind_buffer_)(uint32_t, uint32_t) = nullptr;
  void (*get_texture_parameteriv_)(uint32_t, uint32_t, int*) = nullptr;
  void (*tex_image_2d_)(uint32_t, int, int, int, int, int, uint32_t, uint32_t,
                        const void*) = nullptr;
  void (*copy_tex_sub_image_2d_)(uint32_t, int, int, int, int, int, int, int) = nullptr;
  void (*copy_tex_image_2d_)(uint32_t, int, uint32_t, int, int, int, int, int) = nullptr;
  void (*gen_textures_)(int, uint32_t*) = nullptr;
  void (*delete_textures_)(int, const uint32_t*) = nullptr;
  void (*bind_texture_)(uint32_t, uint32_t) = nullptr;
  void (*gen_framebuffers_)(int, uint32_t*) = nullptr;
  void (*delete_framebuffers_)(int, const uint32_t*) = nullptr;
  void (*framebuffer_texture_2d_)(uint32_t, uint32_t, uint32_t, uint32_t, int) = nullptr;
  uint32_t (*check_framebuffer_status_)(uint32_t) = nullptr;
  void (*read_buffer_)(uint32_t) = nullptr;
  void (*draw_buffer_)(uint32_t) = nullptr;
};

}  // namespace glcave::slave
