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

// The visibility part of the light field: per PSF the (element A, element B) pairs, flattened.
struct LightField {
  std::vector<std::vector<uint32_t>> pairs;
  std::vector<uint32_t> crossingsPerTexel;  // the per-texel normaliser (same for both sides)
  uint64_t crossings = 0;                   // all ray-surface crossings: the light field elements
  uint64_t pairCount = 0;
  uint64_t bytes() const;
};

LightField buildLightField(const Scene& scene, const DirectionSet& dirs, const TexelLayout& layout,
                           int resolution, int threads);

enum class Accumulation { Float32, Float64 };

struct IterationReport {
  int iteration = 0;      // 1-based
  double received = 0.0;  // power received by all elements in this iteration (W, channel mean)
  double seconds = 0.0;   // since propagation began
};

struct Propagation {
  std::vector<float> irradiance;  // 6 per texel: front rgb, back rgb
  std::vector<double> received;   // per iteration, as IterationReport::received
  double emitted = 0.0;           // sum over emitting front sides of pi Le A (channel mean)
  double absorbed = 0.0;          // sum over iterations of (1 - rho) dE A (channel mean)
  double pending = 0.0;           // reflected in the last iteration, not yet propagated
  int iterations = 0;
  double seconds = 0.0;
};

struct PropagateOptions {
  int iterations = 8;
  double relativeResidualStop = 0.0;  // stop once received_k / received_1 falls below this
  Accumulation accumulation = Accumulation::Float32;
  int threads = 1;
  std::function<void(const IterationReport&)> progress;
};

Propagation propagate(const Scene& scene, const TexelLayout& layout, const LightField& field,
                      const PropagateOptions& options);

}  // namespace glcave::vlf
