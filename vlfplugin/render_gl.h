// GPU renderer of a baked VLF: OpenGL 3.3 core on its own headless EGL context (Mesa's
// surfaceless platform, llvmpipe here; create/render), or in the context current, glcave-host's,
// through the host's GL loader (createInCurrentContext/draw). Diffuse surfaces are textured from
// irradiance atlases built from the baked texels. By default a depth pre-pass, then one geometry
// pass shading only the nearest fragments: the diffuse triangles as a plain textured render, then
// the triangles with a radiance tile, whose fragments look up the spherical triangle around the
// view direction (its three PSFs from one fetch, the barycentric weights from the gnomonic cell
// of the base face and the tile texels' alpha) and blend the three tile radiances of the hit's
// texel, which hold its diffuse part too. setSeparatePasses runs the
// paper's passes instead (docs/vlf.md): a G-buffer pass (diffuse radiance, world position, face id
// and texel, stencil = has a radiance tile), a direction pass (the three PSFs and their weights)
// and a final pass that fetches and blends the tiles, on the stencilled pixels only; same image.
#pragma once

#include <memory>
#include <string>

#include "vlfplugin/image.h"
#include "vlfplugin/vlf_file.h"

namespace glcave::vlf {

struct GpuTiming {
  double seconds = 0.0;      // one frame, all passes, between glFinish calls (wall clock)
  double cpuSeconds = 0.0;   // the same frame in process CPU time (llvmpipe's threads included):
                             // the work, whatever else runs on the machine
  uint64_t tiledPixels = 0;  // with setCountTiledPixels: fragments that looked up the tiles
  // With setPassTimes, the one-pass render's process CPU time per pass: [0] the depth pre-pass,
  // [1] the diffuse triangles, [2] the triangles with a radiance tile (each ended by a glFinish,
  // which the frame's own time then includes; 0 for a pass not run).
  double passCpuSeconds[3] = {0.0, 0.0, 0.0};
};

struct GpuMemory {
  uint64_t atlas = 0, tiles = 0, directions = 0, geometry = 0, framebuffers = 0;
  uint64_t total() const { return atlas + tiles + directions + geometry + framebuffers; }
};

class GlVlfRenderer {
 public:
  // Creates its own EGL context (current on the calling thread) and uploads the VLF. nullptr
  // with a one-line *error on failure (no EGL, no GL 3.3 core, atlas too large).
  static std::unique_ptr<GlVlfRenderer> create(const VlfData& data, std::string* error);
  // Uploads the VLF into the GL context current now (glcave-host's, in the plugin), its entry
  // points got through `loader` (the host's gl_get_proc_address); GL state is put back as found.
  // Such a renderer draws (below) and does not render(). Destroy it with that context current.
  static std::unique_ptr<GlVlfRenderer> createInCurrentContext(const VlfData& data,
                                                               void* (*loader)(const char*),
                                                               std::string* error);
  ~GlVlfRenderer();
  // Draws the VLF (all passes, into its own G-buffer at the current viewport's size) into the
  // bound draw framebuffer at the current viewport, depth-tested (GL_LESS) against what is there
  // and writing depth, colour sRGB-encoded as writeSrgbPng. camera.width/height are ignored
  // (the viewport's); near/far make the projection that depth and the CAVE camera call
  // (glcaveCameraMatrices, when the loader has it) use. The GL state it changes (program, VAO,
  // array buffer, framebuffers, renderbuffer, viewport, textures of units 0..11, active unit,
  // depth/stencil/blend/cull/scissor state) is put back as found.
  bool draw(const Camera& camera, double nearPlane, double farPlane, std::string* error);
  // Renders the VLF (all passes); or, with diffuseOnly, the plain textured diffuse render of the
  // same scene in one pass (the cost baseline).
  bool render(const Camera& camera, RgbImage* out, GpuTiming* timing, std::string* error,
              bool diffuseOnly = false);
  const GpuMemory& memory() const { return memory_; }
  // The paper's separate passes (G-buffer, direction pass writing PSF indices and weights into
  // two render targets, final pass reading them) instead of the default one geometry pass.
  void setSeparatePasses(bool on) { separatePasses_ = on; }
  // The one-pass render starts with a depth-only pass of all triangles and then shades only the
  // fragments at the nearest depth, so that each pixel runs one fragment shader whatever the
  // viewpoint's overdraw (default on; off: the shading passes depth-test against each other).
  void setDepthPrepass(bool on) { depthPrepass_ = on; }
  // render() counts the fragments that look up the radiance tiles (an occlusion query around the
  // tiled triangles, or the direction pass), into GpuTiming::tiledPixels. Off by default: the
  // query is not free on llvmpipe.
  void setCountTiledPixels(bool on) { countTiled_ = on; }
  // render() ends each pass of the one-pass render with a glFinish and records its CPU time in
  // GpuTiming::passCpuSeconds (off by default: the extra finishes cost time of their own).
  void setPassTimes(bool on) { passTimes_ = on; }
  const std::string& rendererName() const { return renderer_; }

 private:
  struct Impl;
  GlVlfRenderer();
  static bool upload(GlVlfRenderer& r, const VlfData& data, std::string* error);
  std::unique_ptr<Impl> impl_;
  GpuMemory memory_;
  std::string renderer_;
  bool separatePasses_ = false;
  bool countTiled_ = false;
  bool passTimes_ = false;
  bool depthPrepass_ = true;
};

}  // namespace glcave::vlf
