// VLF propagation for diffuse scenes (Slater et al. 2004, Mortensen et al. 2007 sec. 3): every PSF
// ray's consecutive crossings (a, b) along +dir form a segment that carries radiance both ways:
// from a's side facing +dir to b's side facing -dir and back. Irradiance is gathered per texel
// side and normalised per texel, E = pi * (sum of incoming L over its crossings) / (crossings),
// so a constant radiance field gives E = pi L exactly. Emission, then Neumann iterations:
// dL_0 = Le, dE_k = gather(dL_{k-1}), dL_k = (rho / pi) dE_k, E = sum_k dE_k.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "vlfplugin/directions.h"
#include "vlfplugin/scene.h"
#include "vlfplugin/texels.h"

namespace glcave::vlf {

// Non-diffuse (specular) texels hold, per side, one radiance per PSF: the PSF's direction on
// that side's hemisphere (the sign of d_p with d_p . n_side > 0). Slot p of a side is both the
// direction radiance arrives from and the direction it leaves in.
struct DirectionalLayout {
  static constexpr uint32_t kNone = UINT32_MAX;
  uint32_t psfs = 0;
  std::vector<uint32_t> base;  // per triangle: its first non-diffuse texel, or kNone (diffuse)
  uint32_t texels = 0;         // non-diffuse texels; elements = 2 * texels
  static DirectionalLayout make(const Scene& scene, const TexelLayout& layout, uint32_t psfs);
  bool any() const { return texels > 0; }
};

// Reflection operator of one (material, side normal): for each outgoing slot j the incoming
// slots k and weights (summing to 1 where all are valid; times Ks). Mirror: the three corners of
// the spherical triangle around the mirror direction; glossy: the cos^Ns lobe times cos(theta_k).
struct ReflectionOperator {
  std::vector<uint32_t> start;  // psfs + 1 offsets
  std::vector<uint32_t> slot;
  std::vector<float> weight;
};
ReflectionOperator makeReflectionOperator(const DirectionSet& dirs, const glm::dvec3& normal,
                                          const Material& m);

// The visibility part of the light field: per PSF the (element A, element B) pairs, flattened.
struct LightField {
  std::vector<std::vector<uint32_t>> pairs;
  // Segments with a non-diffuse end: (A, B, nd element of A or kNone, nd element of B or kNone).
  std::vector<std::vector<uint32_t>> ndPairs;
  DirectionalLayout directional;
  std::vector<uint32_t> ndCrossings;        // per non-diffuse texel and PSF: crossings (normaliser)
  std::vector<uint32_t> crossingsPerTexel;  // the per-texel normaliser (same for both sides)
  uint64_t crossings = 0;                   // all ray-surface crossings: the light field elements
  uint64_t pairCount = 0;
  uint64_t bytes() const;
};

LightField buildLightField(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                           int resolution, int threads);
// How frequently buildLightField scales (memory of the visibility) is documented in docs/vlf.md.

enum class Accumulation { Float32, Float64 };

struct IterationReport {
  int iteration = 0;      // 1-based
  double received = 0.0;  // power received by all elements in this iteration (W, channel mean)
  double seconds = 0.0;   // since propagation began
};

struct Propagation {
  std::vector<float> irradiance;  // 6 per texel: front rgb, back rgb
  // Outgoing directional (specular) radiance of the non-diffuse elements: per element
  // (2 * nd texel + side) psfs RGB triples; excludes the diffuse part and emission.
  std::vector<float> directional;
  std::vector<double> received;  // per iteration, as IterationReport::received
  double emitted = 0.0;          // sum over emitting front sides of pi Le A (channel mean)
  double absorbed = 0.0;         // sum over iterations of (1 - rho) dE A (channel mean)
  double pending = 0.0;          // reflected in the last iteration, not yet propagated
  int iterations = 0;
  double seconds = 0.0;
};

struct PropagateOptions {
  int iterations = 8;
  double relativeResidualStop = 0.0;  // stop once received_k / received_1 falls below this
  Accumulation accumulation = Accumulation::Float32;
  int threads = 1;
  std::function<void(const IterationReport&)> progress;
  // Exact direct light: when set (6 per texel, front rgb, back rgb), the first iteration's
  // irradiance of every element is this instead of the VLF's gather; emission still travels the
  // light field into the non-diffuse elements' directional slots (light seen in a mirror).
  const std::vector<float>* directIrradiance = nullptr;
  // Per-texel diffuse albedo (3 per texel, texelAlbedo) when the caller has it already; else it
  // is computed here.
  const std::vector<float>* texelAlbedo = nullptr;
  // Per-texel specular reflectance (3 per texel, texelSpecular): the Ks that scales each
  // non-diffuse texel's reflected radiance and enters the power balance; nullptr: computed here
  // when the scene has a specular texture, else every texel has its material's Ks.
  const std::vector<float>* texelSpecular = nullptr;
};

Propagation propagate(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                      const LightField& field, const PropagateOptions& options);

}  // namespace glcave::vlf
