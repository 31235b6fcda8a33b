// The irradiance volume on the GPU (docs/vlf.md "Irradiance volume for dynamic objects"): seven
// RGBA32F 3D textures holding each voxel's 28 floats (27 validity-premultiplied irradiance SH
// coefficients and the validity, IrradianceVolume::data in order: texture t has floats 4t..4t+3),
// LINEAR filtering and CLAMP_TO_EDGE, so the hardware's trilinear filter returns sum t_i v_i E_i
// and sum t_i v_i in one fetch per texture; the snippet divides and evaluates the nine harmonics at
// the normal: evalIrradianceVolume without visibility or wall test. Two more RGBA32F textures
// hold the free distances (+x -x +y -y, +z -z) for irradianceVolumeSealed, the wall-tested
// variant (eight texelFetch taps per texture: evalIrradianceVolume with wallTest).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "vlfplugin/irradiance_volume.h"

namespace glcave::vlf {

// GLSL (3.30 core and later; no #version line) declaring
//   uniform sampler3D irrVolume0 .. irrVolume6, irrFree0, irrFree1;
//   uniform vec3 irrLo, irrHi, irrBand; uniform ivec3 irrSize; uniform bool irrClamp;
//   vec3 irradianceVolume(vec3 worldPosition, vec3 normal);        // validity weights
//   vec3 irradianceVolumeSealed(vec3 worldPosition, vec3 normal);  // and the axis wall test
// irrBand = the window factors (w_0, w_1, w_2) of shWindowFactors; irrClamp: clamp E at zero.
extern const char* const kIrradianceVolumeGlsl;

class GlIrradianceVolume {
 public:
  // Uploads `volume` into nine 3D textures of the GL context current now; entry points through
  // `loader` (eglGetProcAddress, or glcave-host's gl_get_proc_address). nullptr and one line in
  // *error on failure (missing entry point, GL error, texture too large). Texture bindings of the
  // active unit are put back as found.
  static std::unique_ptr<GlIrradianceVolume> upload(const IrradianceVolume& volume,
                                                    void* (*loader)(const char*),
                                                    std::string* error);
  ~GlIrradianceVolume();  // deletes the textures: the context must be current
  GlIrradianceVolume(const GlIrradianceVolume&) = delete;
  GlIrradianceVolume& operator=(const GlIrradianceVolume&) = delete;
  // For the program in use: binds the textures to units firstUnit..firstUnit+8 and sets the
  // snippet's uniforms (window, clamp, bounds, size). Leaves the active texture unit at
  // firstUnit + 8.
  void bind(unsigned program, int firstUnit, ShWindow window, bool clampZero) const;
  const std::array<unsigned, 9>& textures() const { return tex_; }
  uint64_t gpuBytes() const { return bytes_; }

 private:
  struct Gl;
  GlIrradianceVolume();
  std::unique_ptr<Gl> gl_;
  std::array<unsigned, 9> tex_{};
  std::array<int, 3> n_{0, 0, 0};
  glm::dvec3 lo_{0.0}, hi_{0.0};
  uint64_t bytes_ = 0;
};

}  // namespace glcave::vlf
