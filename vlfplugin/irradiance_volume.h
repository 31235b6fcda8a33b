// Irradiance volume derived from a baked VLF (issue 8, docs/vlf.md "Irradiance volume for dynamic
// objects"): the scene's bounds cut into NX x NY x NZ voxels; at each voxel centre the incident
// radiance L(w) is gathered from the VLF (for each gather direction the VLF's radiance leaving the
// surface the ray from the centre hits, VlfShading::radiance, as the CPU renderer does), projected
// to real spherical harmonics of bands 0..2 and turned into irradiance coefficients by the
// cosine-lobe convolution. A dynamic object evaluates E(p, n) by trilinear interpolation of the
// eight nearest voxels, weighted by their validity.
//
// Spherical-harmonic convention (the only one used here, in C++ and in the GLSL snippet):
//   real, orthonormal over the unit sphere (integral of Y_lm^2 dw = 1), no Condon-Shortley phase
//   (every constant positive), w = (x, y, z) a unit direction in world space pointing FROM the
//   point TOWARDS where the light comes from (the incident direction, reversed ray direction of
//   the light):
//     Y00 = 0.282095                      (1 / (2 sqrt(pi)))
//     Y1-1 = 0.488603 y   Y10 = 0.488603 z   Y11 = 0.488603 x      (sqrt(3 / (4 pi)))
//     Y2-2 = 1.092548 xy  Y2-1 = 1.092548 yz  Y21 = 1.092548 xz     (sqrt(15 / (4 pi)))
//     Y20 = 0.315392 (3 z^2 - 1)                                     (sqrt(5 / (16 pi)))
//     Y22 = 0.546274 (x^2 - y^2)                                     (sqrt(15 / (16 pi)))
//   coefficient order k = 0..8: Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22.
//   Radiance coefficients L_lm = integral L(w) Y_lm(w) dw; irradiance coefficients
//   E_lm = A_l L_lm with the clamped-cosine band factors A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4
//   (Ramamoorthi and Hanrahan 2001); E(n) = sum_lm w_l E_lm Y_lm(n), w_l the deringing window
//   (1 without one). A constant radiance L gives E = pi L for every n.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vlfplugin/raytrace.h"
#include "vlfplugin/shading.h"

namespace glcave::vlf {

inline constexpr int kShCount = 9;
// The nine basis functions at unit direction w (order above).
std::array<double, kShCount> shBasis(const glm::dvec3& w);
// A_l of band l (0..2).
double shBandFactor(int l);
// Band of coefficient k.
inline int shBand(int k) {
  return k == 0 ? 0 : (k < 4 ? 1 : 2);
}

// Nine RGB coefficients.
struct ShRgb {
  std::array<glm::dvec3, kShCount> c{};
  ShRgb& operator+=(const ShRgb& o) {
    for (int k = 0; k < kShCount; ++k) c[k] += o.c[k];
    return *this;
  }
};

// A quadrature over the sphere: unit directions and solid-angle weights summing to 4 pi. From the
// VLF's icosahedral direction set at frequency f (all 10 f^2 + 2 directions, each weighted by a
// third of the areas of its spherical triangles).
struct SphereQuadrature {
  std::vector<glm::dvec3> dirs;
  std::vector<double> weight;
  static SphereQuadrature icosahedral(int frequency);
};

// Projection of a radiance function given at the quadrature's directions: L_lm = sum w_k L_k Y_lm.
ShRgb projectRadiance(const SphereQuadrature& q, const std::vector<glm::dvec3>& radiance);
// Adds a directional source (radiance integrating to `power` per channel, from direction w).
void addDirectionalSource(ShRgb* radianceSh, const glm::dvec3& w, const glm::dvec3& power);
// L_lm -> E_lm = A_l L_lm.
ShRgb irradianceFromRadiance(const ShRgb& radianceSh);

// Deringing of the evaluation: band window w_l over bands 1, 2 (a window of length 3, l / 3):
// Hanning w_l = (1 + cos(pi l / 3)) / 2 (0.75, 0.25); Lanczos sigma w_l = sinc(pi l / 3)
// (0.827, 0.413); and/or clamping each channel of E at zero.
enum class ShWindow { kNone, kHanning, kLanczos };
std::array<double, 3> shWindowFactors(ShWindow w);
const char* shWindowName(ShWindow w);
std::optional<ShWindow> parseShWindow(const std::string& name);

struct IrradianceEval {
  ShWindow window = ShWindow::kNone;
  bool clampZero = true;
  // CPU only: a voxel whose centre the segment from p does not see (Embree, this scene) gets
  // weight 0: light does not leak through a wall between p and the voxel centre.
  const RayScene* visibility = nullptr;
  // CPU and GPU (irradianceVolumeSealed): the axis wall test. A voxel gets weight 0 when, along
  // an axis, p lies farther from its centre than the free distance stored for that direction
  // (the first surface the centre's axis ray meets): a wall between the centre and p, exact for
  // walls perpendicular to an axis that cover the centre's axis line.
  bool wallTest = false;
};
// E(n) of irradiance coefficients.
glm::dvec3 evalIrradianceSh(const ShRgb& irradianceSh, const glm::dvec3& n,
                            const IrradianceEval& how = {});

struct IrradianceVolumeOptions {
  // Voxels per axis; when voxelSize > 0 it wins: ceil(extent / voxelSize) per axis (>= 1).
  std::array<int, 3> resolution{8, 8, 8};
  double voxelSize = 0.0;
  // Gather directions: the icosahedral set of this frequency (2562 directions at 16); 0: the bake's
  // own f. The VLF's surface radiance is looked up along each (diffuse: the texel's, non-diffuse:
  // the blend of the three PSF slots around the direction), so a finer set than the bake's only
  // samples the emitters' solid angle better (docs/vlf.md: the bake's 642 directions alias a
  // small emitter).
  int gatherFrequency = 16;
  // A voxel centre is invalid (weight 0) when more than this fraction of its gather rays hit a
  // triangle's back side (it lies inside a closed solid or behind a one-sided wall).
  double backFaceLimit = 0.25;
  int threads = 0;
};

// One gathered point: irradiance coefficients and the fraction of rays that met a back side.
struct IrradianceSample {
  ShRgb e;
  double backFraction = 0.0;
};

// Gathers the VLF's radiance at p over q's directions (Embree rays, VlfShading::radiance at the
// hit towards p; a miss is 0) and projects it: the VLF's own irradiance at p, no interpolation.
IrradianceSample gatherVlfIrradiance(const VlfShading& shading, const RayScene& rays,
                                     const SphereQuadrature& q, const glm::dvec3& p);

// The same gather without SH: E(n) = sum_k w_k L_k max(0, d_k . n) (the cosine integral over the
// quadrature), to split the SH band limit from the rest of the error.
glm::dvec3 gatherVlfIrradianceCosine(const VlfShading& shading, const RayScene& rays,
                                     const SphereQuadrature& q, const glm::dvec3& p,
                                     const glm::dvec3& n);

struct IrradianceVolume {
  std::array<int, 3> n{0, 0, 0};
  glm::dvec3 lo{0.0},
      hi{0.0};  // voxel (i, j, k) has centre lo + (i + 0.5, j + 0.5, k + 0.5) * size
  uint32_t gatherDirections = 0;
  // Per voxel (x fastest, then y, then z) 28 float32: the 27 irradiance coefficients E_lm
  // (coefficient-major, RGB: [3 k + channel]) multiplied by the validity, then the validity (0 or
  // 1). Premultiplied so that hardware trilinear filtering of the 7 RGBA textures gives the
  // validity-weighted sum directly (docs/vlf.md).
  std::vector<float> data;
  static constexpr int kFloatsPerVoxel = 28;
  // Per voxel 6 float32: the free distance from the centre along +x, -x, +y, -y, +z, -z to the
  // first surface, in voxel edges of that axis, capped at 1 (the axis wall test).
  std::vector<float> freeDistance;
  size_t voxels() const { return size_t(n[0]) * size_t(n[1]) * size_t(n[2]); }
  // Memory: voxels x (28 + 6) float32 (in RAM and in the file; on the GPU 36, in 9 RGBA32F
  // textures).
  uint64_t bytes() const { return uint64_t(voxels()) * (kFloatsPerVoxel + 6) * sizeof(float); }
  glm::dvec3 voxelSize() const { return (hi - lo) / glm::dvec3(n[0], n[1], n[2]); }
  glm::dvec3 centre(int i, int j, int k) const {
    return lo + (glm::dvec3(i, j, k) + 0.5) * voxelSize();
  }
  size_t index(int i, int j, int k) const {
    return (size_t(k) * size_t(n[1]) + size_t(j)) * size_t(n[0]) + size_t(i);
  }
  float validity(size_t voxel) const { return data[voxel * kFloatsPerVoxel + 27]; }
  size_t validCount() const;
};

struct IrradianceBuildStats {
  double seconds = 0.0;
  uint64_t rays = 0;
  size_t invalid = 0;
};

// Builds the volume over the scene's bounds (grown by 1e-4 of the diagonal on each side).
IrradianceVolume buildIrradianceVolume(const VlfShading& shading, const RayScene& rays,
                                       const IrradianceVolumeOptions& options,
                                       IrradianceBuildStats* stats = nullptr);
// Resolution for a target voxel edge (ceil(extent / size) per axis, clamped to [1, 1024]).
std::array<int, 3> resolutionForVoxelSize(const Bounds3f& bounds, double voxelSize);

// E(p, n): trilinear over the eight nearest voxel centres (indices clamped at the faces, as GL's
// CLAMP_TO_EDGE), weights t_i v_i renormalised (v_i validity, times visibility when how.visibility
// is set); 0 when all eight weigh 0.
glm::dvec3 evalIrradianceVolume(const IrradianceVolume& vol, const glm::dvec3& p,
                                const glm::dvec3& n, const IrradianceEval& how = {});
// The interpolated coefficients themselves (false when all weights are 0).
bool interpolateIrradianceVolume(const IrradianceVolume& vol, const glm::dvec3& p, ShRgb* out,
                                 const IrradianceEval& how = {});

// File (".irv", beside the .vlf), little-endian, uncompressed:
//   0 8 magic "GLCAVIRV"   8 u32 version (1)   12 u32 NX   16 u32 NY   20 u32 NZ
//   24 6 x f64 lo, hi   72 u32 gather directions   76 u32 floats per voxel (34)
//   80 u64 payload bytes (= NX NY NZ 34 4)   88 payload: float32, IrradianceVolume::data
//   (28 per voxel) then freeDistance (6 per voxel)
//   end: u32 CRC-32 (zlib) of every byte before it.
inline constexpr uint32_t kIrvVersion = 1;
bool writeIrradianceVolume(const std::string& path, const IrradianceVolume& vol,
                           std::string* error);
// nullopt and a one-line *error naming the file and what is wrong (missing, not a volume,
// version, sizes, truncated, trailing bytes, checksum, non-finite values).
std::optional<IrradianceVolume> readIrradianceVolume(const std::string& path, std::string* error);

// Reference irradiance E(p, n) of the scene by the path tracer renderReference (the same material
// model): `directions` stratified cosine-weighted directions about n, each a 1 x 1 camera at p with
// samplesPerDirection paths; E = pi x mean radiance. standardError by collapsed strata
// (neighbouring strata paired). directions is rounded to an even square.
struct ReferenceIrradiance {
  glm::dvec3 e{0.0}, standardError{0.0};
};
ReferenceIrradiance referenceIrradiance(const Scene& scene, const RayScene& rays,
                                        const glm::dvec3& p, const glm::dvec3& n, int directions,
                                        int samplesPerDirection, uint64_t seed, int threads);

// Error figures of a volume against the VLF's own gather at random free-space points (and random
// normals), and against reference irradiance at a few points.
struct IrradianceErrorPoint {
  glm::dvec3 p{0.0}, n{0.0};
  glm::dvec3 truth{0.0};  // direct VLF gather (same method) or path-traced reference
};
// `count` random points uniform in the bounds whose own gather is valid (back-face fraction at
// most the limit: free space), each with a random unit normal, truth = direct gather evaluated
// with `how` (no interpolation).
std::vector<IrradianceErrorPoint> freeSpacePoints(const VlfShading& shading, const RayScene& rays,
                                                  const SphereQuadrature& q, const Bounds3f& bounds,
                                                  int count, uint64_t seed, double backFaceLimit,
                                                  const IrradianceEval& how,
                                                  std::vector<ShRgb>* gathered = nullptr);
struct IrradianceError {
  double mean = 0.0, p95 = 0.0, max = 0.0;  // relative error (below), mean, 95th percentile, max
  size_t points = 0, negative = 0;
};
// |E - truth| / max(truth, 0.1 x mean truth of all points), on the channel mean (luminance).
IrradianceError compareIrradiance(const IrradianceVolume& vol,
                                  const std::vector<IrradianceErrorPoint>& points,
                                  const IrradianceEval& how);

}  // namespace glcave::vlf
